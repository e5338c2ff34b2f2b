// Estimator benchmark for the AVR boards: the core's float AQUA-KF (or MEKF, with
// -DSTRAPDOWN_BENCH_MEKF=1) on a fixed synthetic motion, 6D as on an MPU-6050 board, or 9D as on an
// MPU-9250 board with -DSTRAPDOWN_BENCH_9D=1 (the earth's field seen from the same attitude). Each update is
// timed by Timer1 in CPU cycles (platform/avr/avr_clock.hpp) and framed by pin PB0 high/low, so
// a simulator (tests/avr/sim) can time it by its own cycle counter too. Prints one JSON line on
// USART0 at 1 Mbaud, then sleeps with interrupts off (simavr then stops by itself).
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include <math.h>
#include <stdio.h>

#include "platform/avr/avr_clock.hpp"
#include "platform/avr/avr_uart_link.hpp"

#if STRAPDOWN_BENCH_MEKF
#include "core/multiplicative_kalman_filter.hpp"
using Filter = strapdown::MultiplicativeKalmanFilter;
static const char* const kName = "mekf";
#else
#include "core/aqua_kalman_filter.hpp"
using Filter = strapdown::AquaKalmanFilter;
static const char* const kName = "aqua-kf";
#endif
#if STRAPDOWN_BENCH_9D
static const char* const kMode = "9d";
#else
static const char* const kMode = "6d";
#endif

using namespace strapdown;

#define STRAPDOWN_STRING(x) STRAPDOWN_STRING_(x)
#define STRAPDOWN_STRING_(x) #x

namespace {
AvrClock g_clock;
AvrUartLink g_link;
Filter g_filter;  // static: avr-size counts it, as in the board firmware
constexpr int kWarmUp = 5;
constexpr int kUpdates = 40;
// Then still at the tumble's last attitude for 5 s: once the rest detector has settled (its
// low-pass, then its minimum time of 1.5 s), the updates at rest, which also measure the
// gyroscope's bias (for the MEKF its most expensive path), are timed on their own.
constexpr int kStill = 250;

void print(const char* text) {
    size_t n = 0;
    while (text[n]) ++n;
    size_t sent = 0;
    while (sent < n) sent += g_link.write(reinterpret_cast<const uint8_t*>(text) + sent, n - sent);
}
}  // namespace

int main() {
    g_clock.begin();
    sei();
    g_link.begin(1000000UL, 1000000UL);
    DDRB |= _BV(PB0);

    uint32_t total = 0, lowest = 0xFFFFFFFFu, highest = 0, restTotal = 0, restHighest = 0;
    unsigned restUpdates = 0;
    float t = 0.0f, tumbleEnd = 0.0f;  // s
    for (int k = 0; k < kWarmUp + kUpdates + kStill; ++k) {
        const bool still = k >= kWarmUp + kUpdates;
        // 50 Hz, each step some microseconds off it as on a board, which timestamps a sample as it
        // reads it (the simulated Uno: ±100 µs), so that the filters form their Δt-dependent
        // coefficients at every step, as they do there.
        const float dt = 0.02f + 1e-6f * float(int16_t((k * 37) % 201) - 100);
        if (k > 0 && !still) t += dt;
        if (!still) tumbleEnd = t;
        // A smooth tumble, R = Rz(ψ) Ry(θ) Rx(φ) (roll φ, pitch θ, heading ψ), its samples consistent
        // with each other as a real sensor's are (the gyroscope's rates are the attitude's; an
        // inconsistent motion would make the filters take their cheaper outlier paths): the body
        // rates from the Euler angles' rates, the specific force Rᵀ (0, 0, g), the field Rᵀ m.
        const float moving = still ? 0.0f : 1.0f;
        const float roll = 0.6f * sinf(1.3f * t), pitch = 0.4f * sinf(0.9f * t + 1.0f), yaw = 1.2f * sinf(0.5f * t);
        const float rollRate = moving * 0.78f * cosf(1.3f * t), pitchRate = moving * 0.36f * cosf(0.9f * t + 1.0f),
                    yawRate = moving * 0.6f * cosf(0.5f * t);
        const float sr = sinf(roll), cr = cosf(roll), sp = sinf(pitch), cp = cosf(pitch);
        const Vector3T<float> gyr(rollRate - yawRate * sp, pitchRate * cr + yawRate * cp * sr, -pitchRate * sr + yawRate * cp * cr);
        const Vector3T<float> acc(-9.80665f * sp, 9.80665f * sr * cp, 9.80665f * cr * cp);
#if STRAPDOWN_BENCH_9D
        // The field (µT) of the board's simulator (tests/avr/sim): 22 north (+y), 42 down; Rᵀ m =
        // Rx(φ)ᵀ Ry(θ)ᵀ Rz(ψ)ᵀ m.
        const float north = 22.0f, down = 42.0f;
        const float ex = north * sinf(yaw), ey = north * cosf(yaw), ez = -down;  // Rz(ψ)ᵀ m
        const float px = cp * ex - sp * ez, pz = sp * ex + cp * ez;               // Ry(θ)ᵀ
        const Vector3T<float> mag(px, cr * ey + sr * pz, -sr * ey + cr * pz);     // Rx(φ)ᵀ
#else
        (void)yaw;
#endif
        const uint64_t start = g_clock.cycles();
        if (!still) PORTB |= _BV(PB0);  // the simulator's marker frames the tumble's updates only
#if STRAPDOWN_BENCH_9D
        const uint16_t flags = g_filter.update(gyr, acc, mag, dt);
#else
        const uint16_t flags = g_filter.update(gyr, acc, dt);
#endif
        PORTB &= uint8_t(~_BV(PB0));
        const uint32_t cycles = uint32_t(g_clock.cycles() - start);
        if (still) {
            if (flags & kFlagAtRest) {
                restTotal += cycles;
                ++restUpdates;
                if (cycles > restHighest) restHighest = cycles;
            }
            continue;
        }
        if (k < kWarmUp) continue;  // the first step initialises from AQUA: not a typical update
        total += cycles;
        if (cycles < lowest) lowest = cycles;
        if (cycles > highest) highest = cycles;
    }
    char line[320];
    const float* q = g_filter.quaternion().data();
    // avr-libc's printf has no %f by default: the quaternion in 1e-6 units, integers only.
    snprintf(line, sizeof line,
             "{\"mcu\": \"%s\", \"estimator\": \"%s\", \"mode\": \"%s\", \"cycles_per_update\": %lu, \"cycles_min\": %lu, "
             "\"cycles_max\": %lu, \"updates\": %d, \"rest_updates\": %u, \"cycles_at_rest\": %lu, \"cycles_at_rest_max\": %lu, "
             "\"filter_bytes\": %u, \"tumble_end_us\": %ld, \"q_e6\": [%ld, %ld, %ld, %ld]}\n",
             STRAPDOWN_STRING(__AVR_DEVICE_NAME__), kName, kMode, (unsigned long)(total / kUpdates), (unsigned long)lowest,
             (unsigned long)highest, kUpdates, restUpdates, (unsigned long)(restUpdates ? restTotal / restUpdates : 0),
             (unsigned long)restHighest, unsigned(sizeof(Filter)), long(lroundf(tumbleEnd * 1e6f)), long(lroundf(q[0] * 1e6f)),
             long(lroundf(q[1] * 1e6f)), long(lroundf(q[2] * 1e6f)), long(lroundf(q[3] * 1e6f)));
    print(line);
    g_clock.delayMs(5);  // the rest of the line leaves the ring (128 bytes at 1 Mbaud: 1.3 ms)
    cli();
    set_sleep_mode(SLEEP_MODE_PWR_DOWN);
    sleep_enable();
    sleep_cpu();
    for (;;) {
    }
}
