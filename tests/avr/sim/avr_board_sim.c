/*
 * The Arduino AVR firmware run for real, on a simulated ATmega328P or ATmega2560 (libsimavr):
 *
 *   - the firmware ELF (built by firmware/platform/avr/Makefile) runs instruction by instruction;
 *   - a simulated MPU-6050 answers its TWI (I2C) transactions at address 0x68, register by
 *     register (MPU-6000/6050 Register Map rev 4.2: WHO_AM_I, PWR_MGMT_1 reset, SMPLRT_DIV,
 *     GYRO/ACCEL_CONFIG ranges, INT_STATUS data-ready cleared on read, the 14-byte burst at
 *     ACCEL_XOUT_H), with raw counts from a motion profile or a CSV of raw counts, one sample per
 *     output period of the simulated time;
 *   - with --mpu9250 the chip is an MPU-9250 (WHO_AM_I 0x71) and its AK8963 magnetometer answers at
 *     0x0C on the same bus while the MPU's I2C bypass is open (INT_PIN_CFG.BYPASS_EN, its master
 *     off): WIA, the fuse ROM's ASA, CNTL1's modes, ST1's data ready at the mode's rate, HXL..HZH
 *     little-endian, ST2 (overflow) ending a measurement; the field is a constant earth field seen
 *     from the profile's attitude, plus an optional hard iron (--mag-offset);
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

/* A register-file slave on the simulated TWI bus (the MPU, and with --mpu9250 its AK8963): its
   address, its register pointer (the first byte written in a transaction, auto-incremented), and the
   device's own register read/write. Every slave sees every bus event and answers only its own address. */
typedef struct {
    avr_t *avr;
    avr_irq_t *irq;          /* our three irqs: [0] from the AVR's TWI output, [1] to its input, [2] status */
    uint8_t address;         /* 7-bit */
    uint8_t pointer_mask;    /* the register pointer wraps within the device's map */
    uint8_t pointer;         /* register pointer (auto-increment) */
    int selected;            /* addressed in this transaction */
    int expect_pointer;      /* first written byte of a write transaction is the register address */
    int address_write;       /* an SLA+W was just acknowledged (see twi_status_hook) */
    void *device;
    int (*reachable)(void *device);  /* NULL: always; the AK8963 only through the MPU's bypass */
    uint8_t (*read)(void *device, uint8_t reg);
    void (*write)(void *device, uint8_t reg, uint8_t value);
} twi_slave_t;

typedef struct {
    avr_t *avr;
    uint8_t regs[128];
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
    uint8_t who_am_i;        /* 0x68 MPU-6050, 0x71 MPU-9250 (--mpu9250) */
} mpu6050_t;

static void mpu_reset(mpu6050_t *m) {
    memset(m->regs, 0, sizeof m->regs);
    m->regs[REG_PWR_MGMT_1] = 0x40;  /* SLEEP after reset (Register Map 4.28) */
    m->regs[REG_WHO_AM_I] = m->who_am_i;  /* Register Map 4.32; MPU-9250 Register Map 4.37: 0x71 */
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

static uint8_t mpu_read_register(void *device, uint8_t reg) {
    mpu6050_t *m = (mpu6050_t *)device;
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

static void mpu_write_register(void *device, uint8_t reg, uint8_t value) {
    mpu6050_t *m = (mpu6050_t *)device;
    reg &= 0x7F;
    if (reg == REG_PWR_MGMT_1 && (value & 0x80)) {  /* DEVICE_RESET (Register Map 4.28) */
        mpu_reset(m);
        return;
    }
    if (reg == REG_WHO_AM_I || reg == REG_INT_STATUS || (reg >= REG_ACCEL_XOUT_H && reg < REG_ACCEL_XOUT_H + 14)) return;
    m->regs[reg] = value;
}

/* ---------------------------------------------------------------- the AK8963 (MPU-9250's magnetometer) */

/* AK8963 datasheet (MS1356-E-02), 8. Register map: WIA 0x48, ST1 (DRDY bit 0, DOR bit 1), HXL..HZH
   little-endian, ST2 (HOFL bit 3, BITM bit 4), CNTL1 (MODE bits 3-0, BIT bit 4: 16-bit output),
   CNTL2 (SRST), the fuse ROM's ASAX..ASAZ readable in fuse ROM access mode. */
enum {
    AK_WIA = 0x00, AK_INFO = 0x01, AK_ST1 = 0x02, AK_HXL = 0x03, AK_ST2 = 0x09, AK_CNTL1 = 0x0A, AK_CNTL2 = 0x0B,
    AK_ASAX = 0x10, AK_REGISTERS = 0x20,
};
enum { AK_MODE_POWER_DOWN = 0x0, AK_MODE_SINGLE = 0x1, AK_MODE_CONTINUOUS_1 = 0x2, AK_MODE_CONTINUOUS_2 = 0x6,
       AK_MODE_FUSE_ROM = 0xF };

typedef struct {
    mpu6050_t *mpu;          /* its bypass, and the attitude of the sample it last served */
    uint8_t regs[AK_REGISTERS];
    uint8_t asa[3];          /* the fuse ROM's sensitivity adjustments */
    double earth_field[3];   /* µT, in the profile's earth frame (ENU, as the accelerometer's gravity) */
    double hard_iron[3];     /* board axes, in 16-bit counts after the ASA adjustment (0.15 µT) */
    double mode_since;       /* simulated seconds when the measurement mode was set */
    int64_t measured;        /* the continuous mode's measurement last latched (its number since mode_since) */
    int64_t measurements;
    FILE *log;               /* every measurement latched, for the tests: mpu_index,t_s,hx,hy,hz,st2 (raw counts) */
} ak8963_t;

static void ak_reset(ak8963_t *a) {
    memset(a->regs, 0, sizeof a->regs);
    a->regs[AK_WIA] = 0x48;
    a->regs[AK_INFO] = 0x9A;  /* "device information for AKM": some value */
    a->measured = 0;
}

/* Reachable only through the MPU-9250's bypass: INT_PIN_CFG.BYPASS_EN set and USER_CTRL.I2C_MST_EN
   clear (MPU-9250 Register Map 4.15, 4.23); the MPU's reset closes it. */
static int ak_reachable(void *device) {
    const mpu6050_t *m = ((ak8963_t *)device)->mpu;
    return (m->regs[0x37] & 0x02) && !(m->regs[0x6A] & 0x20);
}

/* One measurement into HXL..HZH and ST2, from the attitude of the MPU's last sample: the earth field
   in the board frame, R(q)^T m (FLU body, as the accelerometer's), plus the hard iron; then into the
   AK8963's own axes (MPU-9250 Product Specification 9.1: x_mag = y_board, y_mag = x_board,
   z_mag = -z_board) and its raw counts, the part's sensitivity adjustment undone (the driver applies
   H·((ASA − 128)/256 + 1)), with a small deterministic "noise" as the MPU's. */
static void ak_measure(ak8963_t *a) {
    const double *q = a->mpu->q, *e = a->earth_field;
    const double r[3][3] = {
        {1 - 2 * (q[2] * q[2] + q[3] * q[3]), 2 * (q[1] * q[2] - q[0] * q[3]), 2 * (q[1] * q[3] + q[0] * q[2])},
        {2 * (q[1] * q[2] + q[0] * q[3]), 1 - 2 * (q[1] * q[1] + q[3] * q[3]), 2 * (q[2] * q[3] - q[0] * q[1])},
        {2 * (q[1] * q[3] - q[0] * q[2]), 2 * (q[2] * q[3] + q[0] * q[1]), 1 - 2 * (q[1] * q[1] + q[2] * q[2])}};
    const int bits16 = (a->regs[AK_CNTL1] & 0x10) != 0;
    const double lsb = bits16 ? 0.15 : 0.6;  /* µT per count (datasheet 6.4, 16-bit and 14-bit output) */
    double board[3];
    for (int i = 0; i < 3; ++i)
        board[i] = (r[0][i] * e[0] + r[1][i] * e[1] + r[2][i] * e[2]) + a->hard_iron[i] * 0.15;
    const double mag[3] = {board[1], board[0], -board[2]};
    const double wobble = sin(0.53 * (double)a->measurements) * 0.5;
    int16_t raw[3];
    double sum = 0;
    for (int i = 0; i < 3; ++i) {
        const double adjustment = (a->asa[i] - 128) / 256.0 + 1;
        raw[i] = saturate(mag[i] / lsb / adjustment + wobble);
        a->regs[AK_HXL + 2 * i] = (uint8_t)raw[i];
        a->regs[AK_HXL + 2 * i + 1] = (uint8_t)((uint16_t)raw[i] >> 8);
        sum += fabs(mag[i]);
    }
    /* HOFL: |X| + |Y| + |Z| >= 4912 µT, the measurement range (datasheet 6.4.3.2) */
    a->regs[AK_ST2] = (uint8_t)((bits16 ? 0x10 : 0x00) | (sum >= 4912.0 ? 0x08 : 0x00));
    a->regs[AK_ST1] |= 0x01;  /* DRDY */
    if (a->log)
        fprintf(a->log, "%lld,%.9f,%d,%d,%d,%d\n", (long long)a->mpu->served_index, sim_seconds(a->mpu), raw[0], raw[1],
                raw[2], a->regs[AK_ST2]);
    ++a->measurements;
}

static uint8_t ak_read_register(void *device, uint8_t reg) {
    ak8963_t *a = (ak8963_t *)device;
    const int mode = a->regs[AK_CNTL1] & 0x0F;
    if (reg == AK_ST1 && !(a->regs[AK_ST1] & 0x01)) {
        /* A new measurement at the mode's rate (8 or 100 Hz, datasheet 6.4.3.2), the first one period
           after the mode was set; the single measurement's after its 7.2 ms, then power-down. */
        const double elapsed = sim_seconds(a->mpu) - a->mode_since;
        if (mode == AK_MODE_CONTINUOUS_1 || mode == AK_MODE_CONTINUOUS_2) {
            const int64_t now = (int64_t)floor(elapsed * (mode == AK_MODE_CONTINUOUS_2 ? 100.0 : 8.0));
            if (now > a->measured) {
                if (now > a->measured + 1 && a->measured > 0) a->regs[AK_ST1] |= 0x02;  /* DOR: one was skipped */
                a->measured = now;
                ak_measure(a);
            }
        } else if (mode == AK_MODE_SINGLE && elapsed >= 0.0072) {
            ak_measure(a);
            a->regs[AK_CNTL1] &= 0xF0;  /* back to power-down */
        }
    }
    if (reg >= AK_ASAX && reg < AK_ASAX + 3) return mode == AK_MODE_FUSE_ROM ? a->asa[reg - AK_ASAX] : 0x00;
    const uint8_t value = reg < AK_REGISTERS ? a->regs[reg] : 0x00;
    if (reg == AK_ST2) a->regs[AK_ST1] = 0x00;  /* reading ST2 ends the measurement's read: DRDY, DOR cleared */
    return value;
}

static void ak_write_register(void *device, uint8_t reg, uint8_t value) {
    ak8963_t *a = (ak8963_t *)device;
    if (reg == AK_CNTL2) {
        if (value & 0x01) ak_reset(a);  /* SRST */
        return;
    }
    if (reg == AK_CNTL1) {
        a->regs[AK_CNTL1] = value & 0x1F;
        a->mode_since = sim_seconds(a->mpu);
        a->measured = 0;
        a->regs[AK_ST1] = 0x00;
    }
    /* the rest (WIA, INFO, data, ASA) is read-only; ASTC, I2CDIS ignored */
}

/* simavr's TWI master raises TWI_IRQ_OUTPUT for every bus event; a slave answers on the AVR's
   TWI_IRQ_INPUT at once: an ACK (data bit 0 = 1) for its address and written bytes, the byte for
   a read. No answer is a NACK. */
static void twi_hook(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    twi_slave_t *m = (twi_slave_t *)param;
    avr_twi_msg_irq_t v;
    v.u.v = value;
    if (v.u.twi.msg & TWI_COND_STOP) {
        m->selected = 0;
        return;
    }
    if (v.u.twi.msg & TWI_COND_START) {
        m->selected = (v.u.twi.addr >> 1) == m->address && (!m->reachable || m->reachable(m->device));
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
            m->pointer = v.u.twi.data & m->pointer_mask;
            m->expect_pointer = 0;
        } else {
            m->write(m->device, m->pointer, v.u.twi.data);
            m->pointer = (m->pointer + 1) & m->pointer_mask;
        }
        avr_raise_irq(m->irq + 1, avr_twi_irq_msg(TWI_COND_ACK, m->address, 1));
    } else if (v.u.twi.msg & TWI_COND_READ) {
        const uint8_t byte = m->read(m->device, m->pointer);
        m->pointer = (m->pointer + 1) & m->pointer_mask;
        avr_raise_irq(m->irq + 1, avr_twi_irq_msg(TWI_COND_READ, m->address, byte));
    }
}

/* simavr 1.6 (Debian's) reports an acknowledged SLA+W as 0x28 (TW_MT_DATA_ACK) instead of 0x18
   (TW_MT_SLA_ACK, ATmega328P datasheet, "Status codes for Master Transmitter Mode") when TWDR was
   written before TWINT was cleared, which is always the case; later simavr fixed it (avr_twi.c, "send the address"). The status is
   set, then announced on TWI_IRQ_STATUS, then TWINT raised: correcting TWSR here means the
   firmware sees what a real TWI module reports. */
static void twi_status_hook(struct avr_irq_t *irq, uint32_t value, void *param) {
    (void)irq;
    twi_slave_t *m = (twi_slave_t *)param;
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
            "       [--stack-from ADDR] [--marker-skip N] [--no-imu] [--gyro-offset GX,GY,GZ] [--flash-bytes N]\n"
            "       [--yaw DEG] [--mpu9250 [--mag-offset BX,BY,BZ] [--mag-log FILE]]\n",
            message);
    exit(2);
}

int main(int argc, char **argv) {
    const char *firmware = NULL, *mcu = "atmega2560", *pty = NULL, *eeprom = NULL, *csv = NULL, *served = NULL;
    double seconds = 10.0, still = 2.5, yaw = 0.0;
    int fast = 0, to_stdout = 0, no_imu = 0;
    unsigned long stack_from = 0;
    unsigned long marker_skip = 0;
    unsigned long flash_bytes = 0;
    double gyro_offset[3] = {0, 0, 0};
    int mpu9250 = 0;
    double mag_offset[3] = {0, 0, 0};
    const char *mag_log = NULL;
    for (int i = 1; i < argc; ++i) {
        const char *a = argv[i];
        const int more = i + 1 < argc;
        if (!strcmp(a, "--fast")) fast = 1;
        else if (!strcmp(a, "--stdout")) to_stdout = 1;
        else if (!strcmp(a, "--no-imu")) no_imu = 1;  /* nothing answers at 0x68: every transaction NACKed */
        else if (!strcmp(a, "--mpu9250")) mpu9250 = 1;  /* an MPU-9250 with its AK8963, not an MPU-6050 */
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
        else if (!strcmp(a, "--yaw")) yaw = atof(argv[++i]);  /* the start turned about the earth's up, degrees */
        else if (!strcmp(a, "--mag-log")) mag_log = argv[++i];
        else if (!strcmp(a, "--mag-offset")) {
            /* a hard iron: a field fixed to the board, in its axes, in the AK8963's 16-bit counts after
               the ASA adjustment (0.15 µT): what the board's CAL_MAG_B holds once calibrated */
            if (sscanf(argv[++i], "%lf,%lf,%lf", &mag_offset[0], &mag_offset[1], &mag_offset[2]) != 3)
                usage("--mag-offset wants three counts, BX,BY,BZ");
        }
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
    if ((mag_log || mag_offset[0] || mag_offset[1] || mag_offset[2]) && !mpu9250) usage("--mag-log and --mag-offset need --mpu9250");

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

    /* MPU-6050 (or MPU-9250) on the TWI bus */
    static mpu6050_t m;
    memset(&m, 0, sizeof m);
    m.avr = avr;
    m.who_am_i = mpu9250 ? 0x71 : 0x68;
    m.served_index = -1;
    m.still_seconds = still;
    memcpy(m.gyro_offset, gyro_offset, sizeof gyro_offset);
    /* The profile starts level, turned by --yaw about the earth's up (ENU z, counter-clockwise seen
       from above): an accelerometer cannot see it, a magnetometer can. */
    m.q[0] = cos(yaw * M_PI / 360.0);
    m.q[3] = sin(yaw * M_PI / 360.0);
    mpu_reset(&m);
    if (csv && !(m.csv = fopen(csv, "r"))) die("cannot open the --csv file");
    if (served && !(m.served_log = fopen(served, "w"))) die("cannot write the --served-log file");
    avr_register_io_write(avr, 0xBC, twcr_write_hook, NULL);  /* TWCR, the same on both MCUs */
    static twi_slave_t slaves[2];
    static const char *twi_names[2][3] = {{"twi.mpu.in", "twi.mpu.out", "twi.mpu.status"},
                                          {"twi.ak8963.in", "twi.ak8963.out", "twi.ak8963.status"}};
    memset(slaves, 0, sizeof slaves);
    slaves[0] = (twi_slave_t){.avr = avr, .address = no_imu ? 0xFF : 0x68,  /* 0xFF: no 7-bit address matches */
                              .pointer_mask = 0x7F, .device = &m, .read = mpu_read_register, .write = mpu_write_register};
    /* The AK8963 (--mpu9250): 22 µT north and 42 µT down (a mid-latitude field, dip 62°), in the
       profile's ENU earth frame; fuse ROM values of a real part's order (datasheet 8.3.11). */
    static ak8963_t k8963;
    memset(&k8963, 0, sizeof k8963);
    k8963.mpu = &m;
    k8963.earth_field[1] = 22.0;
    k8963.earth_field[2] = -42.0;
    k8963.asa[0] = 176; k8963.asa[1] = 177; k8963.asa[2] = 165;
    memcpy(k8963.hard_iron, mag_offset, sizeof mag_offset);
    ak_reset(&k8963);
    if (mag_log && !(k8963.log = fopen(mag_log, "w"))) die("cannot write the --mag-log file");
    slaves[1] = (twi_slave_t){.avr = avr, .address = 0x0C, .pointer_mask = AK_REGISTERS - 1, .device = &k8963,
                              .reachable = ak_reachable, .read = ak_read_register, .write = ak_write_register};
    for (int s = 0; s < (mpu9250 ? 2 : 1); ++s) {
        twi_slave_t *t = &slaves[s];
        t->irq = avr_alloc_irq(&avr->irq_pool, 0, 3, twi_names[s]);
        avr_irq_register_notify(t->irq + 0, twi_hook, t);
        avr_irq_register_notify(t->irq + 2, twi_status_hook, t);
        avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_STATUS), t->irq + 2);
        avr_connect_irq(avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_OUTPUT), t->irq + 0);
        avr_connect_irq(t->irq + 1, avr_io_getirq(avr, AVR_IOCTL_TWI_GETIRQ(0), TWI_IRQ_INPUT));
    }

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
    if (k8963.log) fclose(k8963.log);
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
            "{\"cycles\": %llu, \"seconds\": %.6f, \"state\": %d, \"samples_served\": %lld, \"magnetometer_samples\": %lld, "
            "\"uart_bytes\": %llu, "
            "\"uart_dropped\": %llu, \"stack_bytes\": %ld, \"stack_free_bytes\": %ld, \"stack_painted_bytes\": %ld, "
            "\"stack_painted_free_bytes\": %ld, \"marker_count\": %llu, "
            "\"marker_mean_cycles\": %.1f, "
            "\"marker_min_cycles\": %llu, \"marker_max_cycles\": %llu, \"pc\": %u}\n",
            (unsigned long long)avr->cycle, (double)avr->cycle / avr->frequency, state, (long long)m.samples_served,
            (long long)k8963.measurements,
            (unsigned long long)u.bytes_out, (unsigned long long)u.bytes_dropped, stack_used, stack_free, painted_used,
            painted_free,
            (unsigned long long)k.count, k.count ? (double)k.total / k.count : 0.0, (unsigned long long)k.min,
            (unsigned long long)k.max, (unsigned)avr->pc);
    if (pty) unlink(pty);
    return state == cpu_Crashed ? 3 : 0;
}
