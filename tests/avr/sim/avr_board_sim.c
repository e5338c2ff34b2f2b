/*
 * The Arduino AVR firmware run for real, on a simulated ATmega328P or ATmega2560 (libsimavr):
 *
 *   - the firmware ELF (built by firmware/platform/avr/Makefile) runs instruction by instruction;
 *   - a simulated MPU-6050 answers its TWI (I2C) transactions at address 0x68, register by
 *     register (MPU-6000/6050 Register Map rev 4.2: WHO_AM_I, PWR_MGMT_1 reset, SMPLRT_DIV,
 *     GYRO/ACCEL_CONFIG ranges, INT_STATUS data-ready cleared on read, the 14-byte burst at
 *     ACCEL_XOUT_H), with raw counts from a motion profile or a CSV of raw counts, one sample per
 *     output period of the simulated time;
 *   - USART0 is bridged to a pseudo-terminal (symlinked to --pty), so `strapdown record --serial`
 *     reads it like a board's USB port, or to stdout (--stdout);
 *   - the EEPROM is loaded from and saved to a file (--eeprom), so settings survive a restart.
 *
 * Every run is bounded: --seconds of simulated time (a cycle limit), and SIGTERM/SIGINT stop it
 * cleanly (EEPROM saved). Time runs no faster than the wall clock unless --fast.
 * At exit one line of JSON on stderr: cycles run, samples served, stack high-water mark, and the
 * cycles between the edges of a marker pin (PB0 = Arduino pin 8 on the Uno, PB0 = pin 53 on the
 * Mega) that the benchmark firmware raises around each estimator update.
 *
 * It lives in tests/ because it is test equipment, not firmware: nothing of it runs on a board.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <signal.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "avr_eeprom.h"
#include "avr_ioport.h"
#include "avr_twi.h"
#include "avr_uart.h"
#include "sim_avr.h"
#include "sim_elf.h"
#include "sim_irq.h"
#include "sim_time.h"

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int s) { (void)s; g_stop = 1; }

static void die(const char *message) {
    fprintf(stderr, "avr-board-sim: %s\n", message);
    exit(2);
}

/* ---------------------------------------------------------------- the MPU-6050 */

enum {
    REG_SMPLRT_DIV = 0x19, REG_CONFIG = 0x1A, REG_GYRO_CONFIG = 0x1B, REG_ACCEL_CONFIG = 0x1C,
    REG_INT_ENABLE = 0x38, REG_INT_STATUS = 0x3A, REG_ACCEL_XOUT_H = 0x3B, REG_PWR_MGMT_1 = 0x6B,
    REG_WHO_AM_I = 0x75,
};

typedef struct {
    avr_t *avr;
    avr_irq_t *irq;          /* our two irqs: [0] from the AVR's TWI output, [1] to its input */
    uint8_t address;         /* 7-bit */
    uint8_t regs[128];
    uint8_t pointer;         /* register pointer (auto-increment) */
    int selected;            /* addressed in this transaction */
    int expect_pointer;      /* first written byte of a write transaction is the register address */
    int address_write;       /* an SLA+W was just acknowledged (see mpu_twi_status_hook) */
    int64_t served_index;    /* the sample last latched into the output registers */
    /* the sample source */
    FILE *csv;
    int csv_done;
    int16_t csv_row[6];
    int64_t csv_index;
    double still_seconds;
    double gyro_offset[3];   /* counts added to the profile's gyroscope (a bias to calibrate away) */
    double q[4];             /* motion profile: attitude q_EB (w x y z), integrated per sample */
    double profile_time;
    int64_t samples_served;
    FILE *served_log;        /* every sample latched, for the tests: index,t_s,ax..gz */
} mpu6050_t;

static void mpu_reset(mpu6050_t *m) {
    memset(m->regs, 0, sizeof m->regs);
    m->regs[REG_PWR_MGMT_1] = 0x40;  /* SLEEP after reset (Register Map 4.28) */
    m->regs[REG_WHO_AM_I] = 0x68;    /* Register Map 4.32 */
}

static double mpu_rate_hz(const mpu6050_t *m) {
    /* Gyroscope output rate 1 kHz with the DLPF on (DLPF_CFG 1..6), 8 kHz off (Register Map 4.2). */
    const int dlpf = m->regs[REG_CONFIG] & 7;
    const double base = (dlpf == 0 || dlpf == 7) ? 8000.0 : 1000.0;
    return base / (1.0 + m->regs[REG_SMPLRT_DIV]);
}

static double sim_seconds(const mpu6050_t *m) { return (double)m->avr->cycle / (double)m->avr->frequency; }

/* The sample number that is current at the present simulated time (0 while asleep). */
static int64_t mpu_current_index(const mpu6050_t *m) {
    if (m->regs[REG_PWR_MGMT_1] & 0x40) return -1;
    return (int64_t)floor(sim_seconds(m) * mpu_rate_hz(m));
}

/* Motion: still for still_seconds, then a smooth tumble about all three axes (rad/s). */
static void profile_rate(double t, double w[3]) {
    w[0] = 0.8 * sin(0.9 * t);
    w[1] = 0.6 * sin(0.7 * t + 1.0);
    w[2] = 0.5 * cos(0.4 * t);
}

static void profile_step(mpu6050_t *m, double dt, double w[3]) {
    const double t = m->profile_time - m->still_seconds;
    if (t < 0) {
        w[0] = w[1] = w[2] = 0;
    } else {
        profile_rate(t, w);
    }
    /* q ← q ⊗ exp(w dt / 2), body rates */
    const double a = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]) * dt / 2;
    double d[4] = {1, 0, 0, 0};
    if (a > 0) {
        const double s = sin(a) / (a * 2 / dt);
        d[0] = cos(a); d[1] = w[0] * s; d[2] = w[1] * s; d[3] = w[2] * s;
    }
    const double *q = m->q;
    double r[4] = {q[0] * d[0] - q[1] * d[1] - q[2] * d[2] - q[3] * d[3],
                   q[0] * d[1] + q[1] * d[0] + q[2] * d[3] - q[3] * d[2],
                   q[0] * d[2] - q[1] * d[3] + q[2] * d[0] + q[3] * d[1],
                   q[0] * d[3] + q[1] * d[2] - q[2] * d[1] + q[3] * d[0]};
    const double n = sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
    for (int i = 0; i < 4; ++i) m->q[i] = r[i] / n;
    m->profile_time += dt;
}

static int16_t saturate(double v) {
    v = round(v);
    return (int16_t)(v > 32767 ? 32767 : (v < -32768 ? -32768 : v));
}

/* Latches sample `index` into ACCEL_XOUT_H..GYRO_ZOUT_L (big-endian, Register Map 4.17-4.19). */
static void mpu_latch(mpu6050_t *m, int64_t index) {
    int16_t raw[6];
    if (m->csv) {
        while (!m->csv_done && m->csv_index < index) {
            char line[256];
            if (!fgets(line, sizeof line, m->csv)) { m->csv_done = 1; break; }
            int v[6];
            if (sscanf(line, "%d,%d,%d,%d,%d,%d", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) != 6) continue;  /* header */
            for (int i = 0; i < 6; ++i) m->csv_row[i] = (int16_t)v[i];
            ++m->csv_index;
        }
        memcpy(raw, m->csv_row, sizeof raw);
    } else {
        /* Integrate the profile up to this sample's time, then read the ideal sensors. */
        const double dt = 1.0 / mpu_rate_hz(m);
        double w[3] = {0, 0, 0};
        const int64_t steps = index - m->served_index;
        for (int64_t k = 0; k < (steps > 0 ? steps : 1); ++k) profile_step(m, dt, w);
        /* specific force in the body frame: R(q)^T (0, 0, g), FLU body, ENU earth */
        const double *q = m->q, g = 9.80665;
        const double f[3] = {2 * (q[1] * q[3] - q[0] * q[2]) * g, 2 * (q[2] * q[3] + q[0] * q[1]) * g,
                             (1 - 2 * (q[1] * q[1] + q[2] * q[2])) * g};
        const double acc_lsb = 16384.0 / (1 << ((m->regs[REG_ACCEL_CONFIG] >> 3) & 3));  /* LSB per g */
        static const double gyr_lsb[4] = {131.0, 65.5, 32.8, 16.4};                       /* LSB per °/s */
        const double gl = gyr_lsb[(m->regs[REG_GYRO_CONFIG] >> 3) & 3] * 180.0 / M_PI;
        /* a small deterministic "noise" so the filters see no perfectly flat signal */
        const double wobble = sin(0.37 * (double)index) * 0.5;
        for (int i = 0; i < 3; ++i) {
            raw[i] = saturate(f[i] / g * acc_lsb + wobble);
            raw[3 + i] = saturate(w[i] * gl + wobble + m->gyro_offset[i]);
        }
    }
    for (int i = 0; i < 3; ++i) {
        m->regs[REG_ACCEL_XOUT_H + 2 * i] = (uint8_t)((uint16_t)raw[i] >> 8);
        m->regs[REG_ACCEL_XOUT_H + 2 * i + 1] = (uint8_t)raw[i];
        m->regs[REG_ACCEL_XOUT_H + 8 + 2 * i] = (uint8_t)((uint16_t)raw[3 + i] >> 8);
        m->regs[REG_ACCEL_XOUT_H + 8 + 2 * i + 1] = (uint8_t)raw[3 + i];
    }
    m->regs[REG_ACCEL_XOUT_H + 6] = 0x0A;  /* temperature: some value */
    m->regs[REG_ACCEL_XOUT_H + 7] = 0x00;
    if (m->served_log)
        fprintf(m->served_log, "%lld,%.9f,%d,%d,%d,%d,%d,%d\n", (long long)index, sim_seconds(m), raw[0], raw[1],
                raw[2], raw[3], raw[4], raw[5]);
    m->served_index = index;
    ++m->samples_served;
}

static uint8_t mpu_read_register(mpu6050_t *m, uint8_t reg) {
    reg &= 0x7F;
    if (reg == REG_INT_STATUS) {
        /* DATA_RDY_INT: set when a new sample was written to the output registers, cleared on read
           (Register Map 4.16). The output registers are latched when INT_STATUS says so, as the
           device updates them at its output rate. */
        const int64_t now = mpu_current_index(m);
        const int ready = now >= 0 && now > m->served_index;
        if (ready) mpu_latch(m, now);
        return ready ? 0x01 : 0x00;
    }
    return m->regs[reg];
}

static void mpu_write_register(mpu6050_t *m, uint8_t reg, uint8_t value) {
    reg &= 0x7F;
    if (reg == REG_PWR_MGMT_1 && (value & 0x80)) {  /* DEVICE_RESET (Register Map 4.28) */
        mpu_reset(m);
        return;
    }
    if (reg == REG_WHO_AM_I || reg == REG_INT_STATUS || (reg >= REG_ACCEL_XOUT_H && reg < REG_ACCEL_XOUT_H + 14)) return;
    m->regs[reg] = value;
}

/* simavr's TWI master raises TWI_IRQ_OUTPUT for every bus event; a slave answers on the AVR's
   TWI_IRQ_INPUT at once: an ACK (data bit 0 = 1) for its address and written bytes, the byte for
   a read. No answer is a NACK. */
static void mpu_twi_hook(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    mpu6050_t *m = (mpu6050_t *)param;
    avr_twi_msg_irq_t v;
    v.u.v = value;
    if (v.u.twi.msg & TWI_COND_STOP) {
        m->selected = 0;
        return;
    }
    if (v.u.twi.msg & TWI_COND_START) {
        m->selected = (v.u.twi.addr >> 1) == m->address;
        if (m->selected) {
            m->expect_pointer = !(v.u.twi.addr & 1);
            m->address_write = !(v.u.twi.addr & 1);
            avr_raise_irq(m->irq + 1, avr_twi_irq_msg(TWI_COND_ACK, m->address, 1));
        }
        return;
    }
    if (!m->selected) return;
    if (v.u.twi.msg & TWI_COND_WRITE) {
        if (m->expect_pointer) {
            m->pointer = v.u.twi.data & 0x7F;
            m->expect_pointer = 0;
        } else {
            mpu_write_register(m, m->pointer, v.u.twi.data);
            m->pointer = (m->pointer + 1) & 0x7F;
        }
        avr_raise_irq(m->irq + 1, avr_twi_irq_msg(TWI_COND_ACK, m->address, 1));
    } else if (v.u.twi.msg & TWI_COND_READ) {
        const uint8_t byte = mpu_read_register(m, m->pointer);
        m->pointer = (m->pointer + 1) & 0x7F;
        avr_raise_irq(m->irq + 1, avr_twi_irq_msg(TWI_COND_READ, m->address, byte));
    }
}

/* simavr 1.6 (Debian's) reports an acknowledged SLA+W as 0x28 (TW_MT_DATA_ACK) instead of 0x18
   (TW_MT_SLA_ACK, ATmega328P datasheet, "Status codes for Master Transmitter Mode") when TWDR was
   written before TWINT was cleared, which is always the case; later simavr fixed it (avr_twi.c, "send the address"). The status is
   set, then announced on TWI_IRQ_STATUS, then TWINT raised: correcting TWSR here means the
   firmware sees what a real TWI module reports. */
static void mpu_twi_status_hook(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    mpu6050_t *m = (mpu6050_t *)param;
    if (!m->address_write) return;
    m->address_write = 0;
    const uint16_t twsr = 0xB9;  /* TWSR, the same address on the ATmega328P and ATmega2560 */
    if ((value & 0xF8) == 0x28) m->avr->data[twsr] = (uint8_t)((m->avr->data[twsr] & 0x07) | 0x18);
}

/* simavr 1.6 keeps TWINT set when the firmware writes one to it (the TWI vector's flag is
   "sticky" and only an interrupt-driven driver ever saw it go); a real TWI module clears TWINT on
   that write (ATmega328P datasheet, TWCR: "the TWINT Flag must be cleared by software by writing a logic one to it"), and a
   polled master depends on it. Later simavr does this in avr_twi_write(). This write hook runs
   after simavr's own TWCR handler. */
static void twcr_write_hook(struct avr_t *avr, avr_io_addr_t addr, uint8_t v, void *param) {
    (void)param;
    if (v & 0x80) avr->data[addr] &= (uint8_t)~0x80;
}

/* ---------------------------------------------------------------- UART <-> pty */

typedef struct {
    avr_t *avr;
    avr_irq_t *irq;  /* [0] bytes from the AVR, [1] to it, [2] XON, [3] XOFF */
    int master, slave;
    int to_stdout;
    int xon;
    uint8_t in[4096];
    size_t in_head, in_tail;
    uint64_t bytes_out, bytes_dropped;
} uart_bridge_t;

static void uart_out_hook(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    uart_bridge_t *u = (uart_bridge_t *)param;
    const uint8_t byte = (uint8_t)value;
    ++u->bytes_out;
    const int fd = u->to_stdout ? STDOUT_FILENO : u->master;
    if (write(fd, &byte, 1) != 1) ++u->bytes_dropped;  /* nobody reading and the pty is full */
}
static void uart_xon_hook(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq; (void)value;
    ((uart_bridge_t *)param)->xon = 1;
}
static void uart_xoff_hook(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq; (void)value;
    ((uart_bridge_t *)param)->xon = 0;
}

/* Host → AVR: bytes from the pty (or stdin) go in while the AVR's receive FIFO takes them. */
static void uart_pump(uart_bridge_t *u) {
    if (u->in_head == u->in_tail) {
        u->in_head = u->in_tail = 0;
        const int fd = u->to_stdout ? STDIN_FILENO : u->master;
        const ssize_t n = read(fd, u->in, sizeof u->in);
        if (n > 0) u->in_tail = (size_t)n;
    }
    while (u->xon && u->in_head < u->in_tail) avr_raise_irq(u->irq + 1, u->in[u->in_head++]);
}

static void open_pty(uart_bridge_t *u, const char *link) {
    u->master = posix_openpt(O_RDWR | O_NOCTTY);
    if (u->master < 0 || grantpt(u->master) || unlockpt(u->master)) die("cannot create a pseudo-terminal");
    const char *name = ptsname(u->master);
    /* Keep the slave open: the host may close and reopen it without the pty hanging up. */
    u->slave = open(name, O_RDWR | O_NOCTTY);
    struct termios t;
    if (u->slave >= 0 && tcgetattr(u->slave, &t) == 0) {
        cfmakeraw(&t);
        tcsetattr(u->slave, TCSANOW, &t);
    }
    fcntl(u->master, F_SETFL, fcntl(u->master, F_GETFL) | O_NONBLOCK);
    if (link) {
        char temporary[4096];
        snprintf(temporary, sizeof temporary, "%s.new", link);
        unlink(temporary);
        if (symlink(name, temporary) != 0 || rename(temporary, link) != 0) die("cannot create the --pty symlink");
    }
    fprintf(stderr, "avr-board-sim: UART0 on %s%s%s\n", name, link ? " = " : "", link ? link : "");
}

/* ---------------------------------------------------------------- marker pin (PB0) */

typedef struct {
    avr_t *avr;
    avr_cycle_count_t rise;
    uint64_t skip;  /* pulses not counted at the start (initialisation steps) */
    uint64_t count, total, min, max;
} marker_t;

static void marker_hook(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    marker_t *k = (marker_t *)param;
    if (value) {
        k->rise = k->avr->cycle;
    } else if (k->rise && k->skip) {
        --k->skip;
        k->rise = 0;
    } else if (k->rise) {
        const uint64_t d = k->avr->cycle - k->rise;
        k->total += d;
        if (!k->count || d < k->min) k->min = d;
        if (d > k->max) k->max = d;
        ++k->count;
        k->rise = 0;
    }
}

/* ---------------------------------------------------------------- EEPROM file */

static void eeprom_load(avr_t *avr, const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return;  /* first run: the erased EEPROM (0xFF) */
    uint8_t buffer[8192];
    const size_t n = fread(buffer, 1, sizeof buffer, f);
    fclose(f);
    avr_eeprom_desc_t d = {.ee = buffer, .offset = 0, .size = (uint32_t)n};
    avr_ioctl(avr, AVR_IOCTL_EEPROM_SET, &d);
}

static void eeprom_save(avr_t *avr, const char *path, uint32_t size) {
    avr_eeprom_desc_t d = {.ee = NULL, .offset = 0, .size = size};
    /* simavr 1.6 returns -1 from this ioctl even when it worked: d.ee says whether it did */
    avr_ioctl(avr, AVR_IOCTL_EEPROM_GET, &d);
    if (!d.ee) {
        fprintf(stderr, "avr-board-sim: cannot read the EEPROM back\n");
        return;
    }
    char temporary[4096];
    snprintf(temporary, sizeof temporary, "%s.new", path);
    FILE *f = fopen(temporary, "wb");
    if (!f || fwrite(d.ee, 1, size, f) != size || fclose(f) != 0 || rename(temporary, path) != 0)
        fprintf(stderr, "avr-board-sim: cannot write %s\n", path);
}

/* ---------------------------------------------------------------- main */

static double monotonic(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static void usage(const char *message) {
    fprintf(stderr,
            "avr-board-sim: %s\n"
            "usage: avr-board-sim --firmware ELF [--mcu atmega2560|atmega1284p|atmega328p] [--seconds S] [--fast]\n"
            "       [--pty LINK | --stdout] [--eeprom FILE] [--csv RAW.csv] [--still S] [--served-log FILE]\n"
            "       [--stack-from ADDR] [--marker-skip N] [--no-imu] [--gyro-offset GX,GY,GZ] [--flash-bytes N]\n",
            message);
    exit(2);
}

int main(int argc, char **argv) {
    const char *firmware = NULL, *mcu = "atmega2560", *pty = NULL, *eeprom = NULL, *csv = NULL, *served = NULL;
    double seconds = 10.0, still = 2.5;
    int fast = 0, to_stdout = 0, no_imu = 0;
    unsigned long stack_from = 0;
    unsigned long marker_skip = 0;
    unsigned long flash_bytes = 0;
    double gyro_offset[3] = {0, 0, 0};
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const int more = i + 1 < argc;
        if (!strcmp(a, "--fast")) fast = 1;
        else if (!strcmp(a, "--stdout")) to_stdout = 1;
        else if (!strcmp(a, "--no-imu")) no_imu = 1;  /* nothing answers at 0x68: every transaction NACKed */
        else if (!more) usage("an option is missing its value");
        else if (!strcmp(a, "--firmware")) firmware = argv[++i];
        else if (!strcmp(a, "--mcu")) mcu = argv[++i];
        else if (!strcmp(a, "--pty")) pty = argv[++i];
        else if (!strcmp(a, "--eeprom")) eeprom = argv[++i];
        else if (!strcmp(a, "--csv")) csv = argv[++i];
        else if (!strcmp(a, "--served-log")) served = argv[++i];
        else if (!strcmp(a, "--stack-from")) stack_from = strtoul(argv[++i], NULL, 0);
        else if (!strcmp(a, "--marker-skip")) marker_skip = strtoul(argv[++i], NULL, 0);
        else if (!strcmp(a, "--flash-bytes")) flash_bytes = strtoul(argv[++i], NULL, 0);
        else if (!strcmp(a, "--still")) still = atof(argv[++i]);
        else if (!strcmp(a, "--gyro-offset")) {
            if (sscanf(argv[++i], "%lf,%lf,%lf", &gyro_offset[0], &gyro_offset[1], &gyro_offset[2]) != 3)
                usage("--gyro-offset wants three counts, GX,GY,GZ");
        }
        else if (!strcmp(a, "--seconds")) {
            seconds = atof(argv[++i]);
            if (!(seconds > 0 && seconds <= 3600)) usage("--seconds wants 0 < S <= 3600 (every run is bounded)");
        } else usage("unknown option");
    }
    if (!firmware) usage("--firmware is required");

    elf_firmware_t f;
    memset(&f, 0, sizeof f);
    /* simavr's loader prints what it loaded on stdout, which --stdout keeps for the UART */
    fflush(stdout);
    const int saved_stdout = dup(STDOUT_FILENO);
    dup2(STDERR_FILENO, STDOUT_FILENO);
    const int loaded = access(firmware, R_OK) == 0 && elf_read_firmware(firmware, &f) == 0;
    fflush(stdout);
    dup2(saved_stdout, STDOUT_FILENO);
    close(saved_stdout);
    if (!loaded) {
        fprintf(stderr, "avr-board-sim: cannot read the firmware %s\n", firmware);
        return 2;
    }
    avr_t *avr = avr_make_mcu_by_name(mcu);
    if (!avr) {
        fprintf(stderr, "avr-board-sim: simavr does not know the MCU %s\n", mcu);
        return 2;
    }
    /* --flash-bytes: the chip with more flash than it has, everything else its own (core, registers,
       RAM, EEPROM, interrupt vectors). Only for the functional tests of a program that is over its
       flash budget (tests/support/avr_sim.py: a warning in the test summary says so), never to measure
       the budget; at most 64 KB, so that return addresses stay two bytes as on every chip up to
       128 KB. */
    if (flash_bytes) {
        if (flash_bytes <= avr->flashend + 1UL || flash_bytes > 65536UL)
            usage("--flash-bytes wants more than the chip's flash and at most 65536");
        avr->flashend = flash_bytes - 1;
    }
    avr_init(avr);
    avr->frequency = 16000000;  /* the Arduino boards' crystal */
    avr_load_firmware(avr, &f);
    avr->log = LOG_ERROR;
    if (eeprom) eeprom_load(avr, eeprom);

    /* MPU-6050 on the TWI bus */
    static mpu6050_t m;
    memset(&m, 0, sizeof m);
    m.avr = avr;
    m.address = no_imu ? 0xFF : 0x68;  /* 0xFF: no 7-bit address matches */
    m.served_index = -1;
    m.still_seconds = still;
    memcpy(m.gyro_offset, gyro_offset, sizeof gyro_offset);
    m.q[0] = 1;
    mpu_reset(&m);
    if (csv && !(m.csv = fopen(csv, "r"))) die("cannot open the --csv file");
    if (served && !(m.served_log = fopen(served, "w"))) die("cannot write the --served-log file");
    static const char *twi_names[3] = {"twi.mpu6050.in", "twi.mpu6050.out", "twi.mpu6050.status"};
    m.irq = avr_alloc_irq(&avr->irq_pool, 0, 3, twi_names);
    avr_irq_register_notify(m.irq + 0, mpu_twi_hook, &m);
    avr_irq_register_notify(m.irq + 2, mpu_twi_status_hook, &m);
    avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_STATUS), m.irq + 2);
    avr_register_io_write(avr, 0xBC, twcr_write_hook, NULL);  /* TWCR, the same on both MCUs */
    avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT), m.irq + 0);
    avr_connect_irq(m.irq + 1, avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT));

    /* USART0 */
    static uart_bridge_t u;
    memset(&u, 0, sizeof u);
    u.avr = avr;
    u.master = u.slave = -1;
    u.to_stdout = to_stdout;
    if (to_stdout) fcntl(STDIN_FILENO, F_SETFL, fcntl(STDIN_FILENO, F_GETFL) | O_NONBLOCK);
    else open_pty(&u, pty);
    uint32_t flags = 0;
    avr_ioctl(avr, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
    flags &= ~(uint32_t)(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
    avr_ioctl(avr, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
    static const char *uart_names[4] = {"uart.out", "uart.in", "uart.xon", "uart.xoff"};
    u.irq = avr_alloc_irq(&avr->irq_pool, 0, 4, uart_names);
    avr_irq_register_notify(u.irq + 0, uart_out_hook, &u);
    avr_irq_register_notify(u.irq + 2, uart_xon_hook, &u);
    avr_irq_register_notify(u.irq + 3, uart_xoff_hook, &u);
    avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), u.irq + 0);
    avr_connect_irq(u.irq + 1, avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT));
    avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), u.irq + 2);
    avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), u.irq + 3);

    /* marker pin PB0 */
    static marker_t k;
    memset(&k, 0, sizeof k);
    k.avr = avr;
    k.skip = marker_skip;
    static const char *marker_names[1] = {"marker"};
    avr_irq_t *marker = avr_alloc_irq(&avr->irq_pool, 0, 1, marker_names);
    avr_irq_register_notify(marker, marker_hook, &k);
    avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_IOPORT_GETIRQ('B'), IOPORT_IRQ_PIN0), marker);

    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    signal(SIGPIPE, SIG_IGN);

    const avr_cycle_count_t limit = (avr_cycle_count_t)(seconds * avr->frequency);
    const double start = monotonic();
    int state = cpu_Running;
    uint16_t min_sp = 0xFFFF;
    int sp_half_written = 0;  /* SPH written, SPL not yet (below) */
    /* STRAPDOWN_SIM_STACK_DUMP=PATH: the stack at its deepest point (the PC, then the bytes from SP+1
       to RAMEND), for finding which call chain it was (the return addresses in it, against avr-nm). */
    const char *stack_dump = getenv("STRAPDOWN_SIM_STACK_DUMP");
    static uint8_t deepest[0x10000];
    uint32_t deepest_pc = 0;
    /* and the deepest SP seen at each instruction (by its byte address), to attribute depth to functions */
    static uint16_t sp_at_pc[0x40000 / 2];
    /* STRAPDOWN_SIM_PROFILE=PATH: the CPU cycles spent at each instruction (by its byte address),
       written at exit as "0xADDR CYCLES" lines, to attribute the application's time to functions
       against avr-nm (an interrupt's entry is counted at the instruction it interrupted). */
    const char *profile = getenv("STRAPDOWN_SIM_PROFILE");
    static uint64_t cycles_at_pc[0x40000 / 2];
    while (!g_stop && avr->cycle < limit) {
        for (int i = 0; i < 2000 && state != cpu_Done && state != cpu_Crashed; ++i) {
            /* The instruction about to run: avr-gcc moves SP by `cli; out SPH; out SREG; out SPL`
               (interrupts off, and the SREG write holds them off one more instruction), so between
               the two halves SP reads as the new high byte with the old low byte, up to 255 bytes
               off where the stack never is. Such a half-written SP is not a reading. */
            const uint32_t at = avr->pc;
            const uint16_t op = at + 1 < avr->flashend + 1 ? (uint16_t)(avr->flash[at] | avr->flash[at + 1] << 8) : 0;
            const avr_cycle_count_t before = avr->cycle;
            state = avr_run(avr);
            if (profile && at < 0x40000) cycles_at_pc[at / 2] += avr->cycle - before;
            if ((op & 0xF800) == 0xB800) {  /* OUT A, Rr: A = bits 10-9 and 3-0 */
                const unsigned port = ((op >> 5) & 0x30) | (op & 0x0F);
                if (port == 0x3E) sp_half_written = 1;
                else if (port == 0x3D) sp_half_written = 0;
            }
            if (sp_half_written) continue;
            /* the stack's deepest point, instruction by instruction (SPL/SPH at I/O 0x3D/0x3E) */
            const uint16_t sp = (uint16_t)(avr->data[0x5D] | avr->data[0x5E] << 8);
            if (stack_dump && avr->pc < 0x40000) {
                uint16_t *at = &sp_at_pc[avr->pc / 2];
                if (*at == 0 || sp < *at) *at = sp;
            }
            if (sp < min_sp) {
                min_sp = sp;
                if (stack_dump) {
                    deepest_pc = avr->pc;
                    memcpy(deepest + sp, avr->data + sp, (size_t)(avr->ramend + 1 - sp));
                }
            }
        }
        if (state == cpu_Done || state == cpu_Crashed) break;
        uart_pump(&u);
        if (!fast) {
            /* no faster than real time: the host sees the board's pace */
            const double ahead = (double)avr->cycle / avr->frequency - (monotonic() - start);
            if (ahead > 0.002) usleep((useconds_t)(ahead * 1e6));
        }
    }

    if (eeprom) eeprom_save(avr, eeprom, (uint32_t)(avr->e2end + 1));
    if (stack_dump && min_sp != 0xFFFF) {
        FILE *f = fopen(stack_dump, "w");
        if (f) {
            fprintf(f, "pc 0x%x sp 0x%x\n", (unsigned)deepest_pc, (unsigned)min_sp);
            for (uint32_t a = (uint32_t)min_sp + 1; a <= avr->ramend; ++a) fprintf(f, "%04x %02x\n", (unsigned)a, deepest[a]);
            fprintf(f, "ramend 0x%x\n", (unsigned)avr->ramend);
            for (uint32_t w = 0; w < 0x40000 / 2; ++w)
                if (sp_at_pc[w]) fprintf(f, "at 0x%x 0x%x\n", (unsigned)(w * 2), (unsigned)sp_at_pc[w]);
            fclose(f);
        }
    }
    if (profile) {
        FILE *f = fopen(profile, "w");
        if (f) {
            for (uint32_t w = 0; w < 0x40000 / 2; ++w)
                if (cycles_at_pc[w]) fprintf(f, "0x%x %llu\n", (unsigned)(w * 2), (unsigned long long)cycles_at_pc[w]);
            fclose(f);
        }
    }
    if (m.served_log) fclose(m.served_log);
    /* Stack: the deepest the stack pointer went, and whether it went below the static data's end
       (--stack-from, the ELF's _end): then the stack overwrote variables. The SP trace is exact
       (interrupt frames included). */
    const long stack_used = min_sp == 0xFFFF ? -1 : (long)(avr->ramend - min_sp);
    const long stack_free = stack_from ? (long)min_sp + 1 - (long)stack_from : -1;
    /* The same high-water mark as a debugger reads it on a real board: the firmware paints the
       RAM from _end to RAMEND with 0xA5 before main (arduino_avr_board.cpp, .init1); the bytes from
       _end up that still hold it were never written. (A stack byte that happens to be 0xA5 makes
       this read a byte or so less than the SP trace; a firmware that does not paint reads 0.) */
    long painted_free = -1, painted_used = -1;
    if (stack_from && stack_from <= avr->ramend) {
        uint32_t a = (uint32_t)stack_from;
        while (a <= avr->ramend && avr->data[a] == 0xA5) ++a;
        painted_free = (long)(a - stack_from);
        painted_used = (long)(avr->ramend + 1 - a);
    }
    fprintf(stderr,
            "{\"cycles\": %llu, \"seconds\": %.6f, \"state\": %d, \"samples_served\": %lld, \"uart_bytes\": %llu, "
            "\"uart_dropped\": %llu, \"stack_bytes\": %ld, \"stack_free_bytes\": %ld, \"stack_painted_bytes\": %ld, "
            "\"stack_painted_free_bytes\": %ld, \"marker_count\": %llu, "
            "\"marker_mean_cycles\": %.1f, "
            "\"marker_min_cycles\": %llu, \"marker_max_cycles\": %llu, \"pc\": %u}\n",
            (unsigned long long)avr->cycle, (double)avr->cycle / avr->frequency, state, (long long)m.samples_served,
            (unsigned long long)u.bytes_out, (unsigned long long)u.bytes_dropped, stack_used, stack_free, painted_used,
            painted_free,
            (unsigned long long)k.count, k.count ? (double)k.total / k.count : 0.0, (unsigned long long)k.min,
            (unsigned long long)k.max, (unsigned)avr->pc);
    if (pty) unlink(pty);
    return state == cpu_Crashed ? 3 : 0;
}
