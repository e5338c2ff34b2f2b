#include <doctest/doctest.h>

#include "app/stream_schedule.hpp"
#include "protocol/mavlink.hpp"

using namespace strapdown;

TEST_CASE("a stream with an interval is due once per interval, keeping its phase without catching up") {
    DeviceSettings settings;
    settings.streamIntervalUs[kStreamSysStatus] = 1000.0f;
    StreamSchedule schedule;
    schedule.apply(settings);
    CHECK(schedule.due(kStreamSysStatus, 5000, false));  // the first pass: due at once
    CHECK_FALSE(schedule.due(kStreamSysStatus, 5999, false));
    CHECK(schedule.due(kStreamSysStatus, 6000, false));
    CHECK(schedule.due(kStreamSysStatus, 7100, true));   // on the old phase (7000), not from 7100
    CHECK_FALSE(schedule.due(kStreamSysStatus, 7999, false));
    CHECK(schedule.due(kStreamSysStatus, 20000, false));  // after a stall: one frame, then from now
    CHECK_FALSE(schedule.due(kStreamSysStatus, 20999, false));
    CHECK(schedule.due(kStreamSysStatus, 21000, false));
}

TEST_CASE("interval 0 follows the estimator's steps, a negative one is off") {
    DeviceSettings settings;
    settings.streamIntervalUs[kStreamAttitude] = 0.0f;
    settings.streamIntervalUs[kStreamRawImu] = -1.0f;
    StreamSchedule schedule;
    schedule.apply(settings);
    CHECK(schedule.due(kStreamAttitude, 100, true));
    CHECK_FALSE(schedule.due(kStreamAttitude, 200, false));
    CHECK_FALSE(schedule.due(kStreamRawImu, 300, true));
}

TEST_CASE("SET_MESSAGE_INTERVAL finds the stream by its message, until the settings are applied again") {
    DeviceSettings settings;
    StreamSchedule schedule;
    schedule.apply(settings);
    CHECK(schedule.setInterval(MAVLINK_MSG_ID_RAW_IMU, 20000));
    CHECK(settings.streamIntervalUs[kStreamRawImu] == -1.0f);  // the saved rate stays
    CHECK(schedule.interval(kStreamRawImu) == 20000);
    CHECK(schedule.due(kStreamRawImu, 1000, false));
    CHECK(schedule.setInterval(MAVLINK_MSG_ID_ATTITUDE, -5));
    CHECK_FALSE(schedule.due(kStreamAttitude, 1000, true));
    CHECK_FALSE(schedule.setInterval(MAVLINK_MSG_ID_GPS_RAW_INT, 1000));  // not a stream
    CHECK(StreamSchedule::find(MAVLINK_MSG_ID_GPS_RAW_INT) == -1);
    settings.streamIntervalUs[kStreamSysStatus] = 5000.0f;  // another SR_* setting changed: only it applies
    schedule.apply(settings, kStreamSysStatus);
    CHECK(schedule.interval(kStreamRawImu) == 20000);
    CHECK(schedule.interval(kStreamSysStatus) == 5000);
    schedule.apply(settings);  // a reboot's, a load's: every stream from the settings
    CHECK(schedule.interval(kStreamRawImu) == StreamSchedule::kOff);
}

TEST_CASE("a requested stream is due once at the next pass, whatever its interval") {
    DeviceSettings settings;
    StreamSchedule schedule;
    schedule.apply(settings);  // RAW_IMU off by default
    CHECK_FALSE(schedule.due(kStreamRawImu, 1000, true));
    schedule.request(kStreamRawImu);
    CHECK(schedule.due(kStreamRawImu, 1001, false));
    CHECK_FALSE(schedule.due(kStreamRawImu, 1002, true));
}

TEST_CASE("the schedule's 32-bit times wrap every 71.6 minutes harmlessly: the phase and the rate go on across it") {
    DeviceSettings settings;
    settings.streamIntervalUs[kStreamSysStatus] = 1000.0f;
    StreamSchedule schedule;
    schedule.apply(settings);
    const uint32_t t0 = 0xFFFFFFFFu - 1500u;  // 1.5 ms before the wrap
    CHECK(schedule.due(kStreamSysStatus, t0, false));
    CHECK_FALSE(schedule.due(kStreamSysStatus, t0 + 999u, false));
    CHECK(schedule.due(kStreamSysStatus, t0 + 1000u, false));
    CHECK_FALSE(schedule.due(kStreamSysStatus, t0 + 1999u, false));  // 0x...FFF: across the wrap, not yet
    CHECK(schedule.due(kStreamSysStatus, t0 + 2000u, false));        // 499 after the wrap: on the phase
    CHECK_FALSE(schedule.due(kStreamSysStatus, t0 + 2999u, false));
    CHECK(schedule.due(kStreamSysStatus, t0 + 3100u, false));
    CHECK(schedule.due(kStreamSysStatus, t0 + 60000u, false));  // a stall across it: one frame, then from now
    CHECK_FALSE(schedule.due(kStreamSysStatus, t0 + 60999u, false));
    CHECK(schedule.due(kStreamSysStatus, t0 + 61000u, false));
}

TEST_CASE("an interval from its float (SR_*, SET_MESSAGE_INTERVAL): off when negative, at most 2^31 - 1 µs") {
    CHECK(StreamSchedule::intervalOf(-1.0f) == StreamSchedule::kOff);
    CHECK(StreamSchedule::intervalOf(-1e30f) == StreamSchedule::kOff);
    CHECK(StreamSchedule::intervalOf(0.0f) == 0);
    CHECK(StreamSchedule::intervalOf(20000.7f) == 20000);  // truncated, as the int64 conversion was
    CHECK(StreamSchedule::intervalOf(1e7f) == 10000000);
    CHECK(StreamSchedule::intervalOf(2147483520.0f) == 2147483520);  // the largest float below 2^31, exactly
    CHECK(StreamSchedule::intervalOf(2147483648.0f) == 0x7FFFFFFF);  // 2^31
    CHECK(StreamSchedule::intervalOf(1e12f) == 0x7FFFFFFF);
}
