// The streams the application publishes, written once: which MAVLink message each sends, the
// SR_* parameter that holds its interval and the interval it has by default. The settings take
// their defaults from here (device_settings.hpp), the parameter table its SR_* names
// (parameter_table.cpp), the stream schedule its message ids (stream_schedule.cpp), and the host
// all of it through the binding (strapdown._core.stream_table(), host/binding/core_module.cpp).
#pragma once

#include <cstdint>

#include "protocol/mavlink.hpp"

namespace strapdown {

// The index of a stream in the table and in DeviceSettings::streamIntervalUs. The order is that
// of the stored settings record: append, never reorder.
enum StreamId : uint8_t {
    kStreamHeartbeat = 0,
    kStreamSysStatus,
    kStreamAttitudeQuaternion,
    kStreamAttitude,
    kStreamHighresImu,
    kStreamRawImu,
    kStreamScaledImu,
    kStreamEstimatorStatus,
    kStreamCount
};

// Intervals in µs between frames; 0: every estimator step; −1: off.
constexpr float kEveryEstimatorStep = 0.0f;
constexpr float kStreamOff = -1.0f;

struct StreamInfo {
    StreamId id;
    uint32_t messageId;       // MAVLINK_MSG_ID_*
    const char* parameter;    // SR_*: ≤ 16 characters
    float defaultIntervalUs;
};

// The table, one line per stream in StreamId order: (id, message, SR_* parameter, default interval).
// Expanded here, and by the parameter table for its SR_* entries, so each is written once.
#define STRAPDOWN_STREAMS(STREAM)                                                                          \
    STREAM(kStreamHeartbeat, MAVLINK_MSG_ID_HEARTBEAT, "SR_HEARTBEAT", 1e6f)                               \
    STREAM(kStreamSysStatus, MAVLINK_MSG_ID_SYS_STATUS, "SR_SYS_STATUS", 1e6f)                             \
    STREAM(kStreamAttitudeQuaternion, MAVLINK_MSG_ID_ATTITUDE_QUATERNION, "SR_ATT_QUAT", kEveryEstimatorStep) \
    STREAM(kStreamAttitude, MAVLINK_MSG_ID_ATTITUDE, "SR_ATTITUDE", kEveryEstimatorStep)                   \
    STREAM(kStreamHighresImu, MAVLINK_MSG_ID_HIGHRES_IMU, "SR_HIGHRES_IMU", kEveryEstimatorStep)           \
    /* on request, for calibration */                                                                      \
    STREAM(kStreamRawImu, MAVLINK_MSG_ID_RAW_IMU, "SR_RAW_IMU", kStreamOff)                                \
    /* on request: nominal scale, no calibration */                                                        \
    STREAM(kStreamScaledImu, MAVLINK_MSG_ID_SCALED_IMU, "SR_SCALED_IMU", kStreamOff)                       \
    /* Off: not of MAVLink's standard set, which stock ground stations would count as loss; a      */      \
    /* Strapdown host asks for it on connect (SET_MESSAGE_INTERVAL, host/strapdown/protocol/dialect_streams.py). */ \
    STREAM(kStreamEstimatorStatus, MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS, "SR_EST_STATUS", kStreamOff)

#define STRAPDOWN_STREAM_INFO(id, message, parameter, interval) {id, message, parameter, interval},
constexpr StreamInfo kStreams[kStreamCount] = {STRAPDOWN_STREAMS(STRAPDOWN_STREAM_INFO)};
#undef STRAPDOWN_STREAM_INFO

constexpr bool streamsInIdOrder() {
    for (uint8_t i = 0; i < kStreamCount; ++i)
        if (kStreams[i].id != i) return false;
    return true;
}
static_assert(streamsInIdOrder(), "kStreams[i] is the stream with StreamId i");

}  // namespace strapdown
