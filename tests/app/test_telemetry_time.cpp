#include <doctest/doctest.h>

#include <cstdint>
#include <random>

#include "protocol/mavlink.hpp"
#include "protocol/frame_conventions.hpp"
#include "protocol/telemetry_frames.hpp"

using namespace strapdown;

TEST_CASE("time_boot_ms in 32-bit arithmetic equals the 64-bit division, modulo 2^32, for any time") {
    const uint64_t edges[] = {0,
                              999,
                              1000,
                              1001,
                              0xFFFFFFFFull,
                              0x100000000ull,
                              4294967295999ull,  // the last µs before time_boot_ms wraps
                              4294967296000ull,
                              4294967296001ull,
                              0xFFFFFFFFFFFFFFFFull,
                              0x8000000000000000ull};
    for (const uint64_t us : edges) CHECK(millisecondsOf(us) == uint32_t(us / 1000u));
    std::mt19937_64 random(14);
    for (int i = 0; i < 100000; ++i) {
        const uint64_t us = random() >> (random() % 64);  // every magnitude
        REQUIRE(millisecondsOf(us) == uint32_t(us / 1000u));
    }
}

TEST_CASE("SCALED_IMU: each count times its nominal sensitivity in mg, mrad/s and mgauss, nearest, saturated") {
    const int16_t acc[3] = {4096, -4096, 32767}, gyr[3] = {-1, 0, 32767}, mag[3] = {133, -300, -32768};
    const float accSensitivity = 9.80665f / 4096, gyrSensitivity = 0.000532f, magSensitivity = 0.15f;
    TelemetryFrames frames(1, 1, 0);
    uint8_t buffer[kTelemetryFrameLength];
    const size_t length = frames.scaledImu(1234567, acc, gyr, mag, accSensitivity, gyrSensitivity, magSensitivity, buffer,
                                           sizeof buffer, true, 25.0f);
    REQUIRE(length > 0);
    mavlink_message_t message;
    mavlink_status_t status;
    bool parsed = false;
    for (size_t i = 0; i < length; ++i) parsed = mavlink_parse_char(3, buffer[i], &message, &status) == MAVLINK_FRAMING_OK;
    REQUIRE(parsed);
    mavlink_scaled_imu_t p;
    mavlink_msg_scaled_imu_decode(&message, &p);
    // The form it had: the counts scaled in float first, then each converted and rounded.
    const auto nearest = [](float v) {
        const float r = v >= 0.0f ? v + 0.5f : v - 0.5f;
        return int16_t(r > 32767.0f ? 32767.0f : (r < -32768.0f ? -32768.0f : r));
    };
    const float mg = 1000.0f / 9.80665f;
    CHECK(p.time_boot_ms == 1234);
    CHECK(p.xacc == nearest(float(acc[0]) * accSensitivity * mg));
    CHECK(p.xacc == 1000);
    CHECK(p.yacc == -1000);
    CHECK(p.zacc == nearest(float(acc[2]) * accSensitivity * mg));
    CHECK(p.xgyro == nearest(float(gyr[0]) * gyrSensitivity * 1000.0f));
    CHECK(p.ygyro == 0);
    CHECK(p.zgyro == nearest(float(gyr[2]) * gyrSensitivity * 1000.0f));
    CHECK(p.xmag == nearest(float(mag[0]) * magSensitivity * 10.0f));
    CHECK(p.ymag == -450);
    CHECK(p.zmag == -32768);  // −49,152 mgauss saturates
    CHECK(p.temperature == 2500);
}

TEST_CASE("HIGHRES_IMU: the calibrated vectors in FRD, the field in gauss, as toFrd gives them") {
    const Vector3T<float> acc(0.1f, -9.8f, 3.3f), gyr(-0.01f, 0.02f, -1.5f), mag(20.3f, -4.7f, -45.1f);
    TelemetryFrames frames(1, 1, 0);
    uint8_t buffer[kTelemetryFrameLength];
    const size_t length = frames.highresImu(987654321, acc, gyr, mag, true, buffer, sizeof buffer, false, 0.0f);
    mavlink_message_t message;
    mavlink_status_t status;
    bool parsed = false;
    for (size_t i = 0; i < length; ++i) parsed = mavlink_parse_char(3, buffer[i], &message, &status) == MAVLINK_FRAMING_OK;
    REQUIRE(parsed);
    mavlink_highres_imu_t p;
    mavlink_msg_highres_imu_decode(&message, &p);
    const Vector3T<float> a = toFrd<float>(acc), w = toFrd<float>(gyr), m = toFrd<float>(mag) * 0.01f;
    CHECK(p.time_usec == 987654321u);
    CHECK((p.xacc == a(0) && p.yacc == a(1) && p.zacc == a(2)));
    CHECK((p.xgyro == w(0) && p.ygyro == w(1) && p.zgyro == w(2)));
    CHECK((p.xmag == m(0) && p.ymag == m(1) && p.zmag == m(2)));
    CHECK(p.fields_updated == 0x1FF);
}
