#include "protocol/telemetry_frames.hpp"

#include <strapdown/mavlink.h>

#include "protocol/frame_conventions.hpp"

namespace strapdown {

TelemetryFrames::TelemetryFrames(uint8_t systemId, uint8_t componentId, uint8_t channel)
    : systemId_(systemId), componentId_(componentId), channel_(channel) {}

namespace {
size_t finish(const mavlink_message_t& message, uint8_t* buffer, size_t capacity) {
    if (capacity < kMaximumFrameLength) return 0;
    return mavlink_msg_to_send_buffer(buffer, &message);
}
}  // namespace

size_t TelemetryFrames::heartbeat(uint8_t* buffer, size_t capacity, uint8_t systemStatus) const {
    mavlink_message_t message;
    mavlink_msg_heartbeat_pack_chan(systemId_, componentId_, channel_, &message, MAV_TYPE_GENERIC,
                                    MAV_AUTOPILOT_INVALID, 0, 0, systemStatus);
    return finish(message, buffer, capacity);
}

size_t TelemetryFrames::attitudeQuaternion(const AttitudeSample& s, uint8_t* buffer, size_t capacity) const {
    const Vector4T<float> q = toNedFrd<float>(s.quaternion);
    const Vector3T<float> w = toFrd<float>(s.angularRate);
    const float qArray[4] = {q(0), q(1), q(2), q(3)};
    const float noOffset[4] = {0.0f, 0.0f, 0.0f, 0.0f};  // repr_offset_q: none
    mavlink_message_t message;
    mavlink_msg_attitude_quaternion_pack_chan(systemId_, componentId_, channel_, &message,
                                              static_cast<uint32_t>(s.timeUsec / 1000u), qArray[0], qArray[1],
                                              qArray[2], qArray[3], w(0), w(1), w(2), noOffset);
    return finish(message, buffer, capacity);
}

size_t TelemetryFrames::attitude(const AttitudeSample& s, uint8_t* buffer, size_t capacity) const {
    const Vector3T<float> euler = quat::toEulerZYX<float>(toNedFrd<float>(s.quaternion));  // roll, pitch, yaw
    const Vector3T<float> w = toFrd<float>(s.angularRate);
    mavlink_message_t message;
    mavlink_msg_attitude_pack_chan(systemId_, componentId_, channel_, &message, static_cast<uint32_t>(s.timeUsec / 1000u),
                                   euler(0), euler(1), euler(2), w(0), w(1), w(2));
    return finish(message, buffer, capacity);
}

size_t TelemetryFrames::estimatorStatus(const AttitudeSample& s, uint8_t* buffer, size_t capacity) const {
    const Vector3T<float> b = toFrd<float>(s.gyroscopeBias);
    const float bias[3] = {b(0), b(1), b(2)};
    mavlink_message_t message;
    mavlink_msg_strapdown_estimator_status_pack_chan(systemId_, componentId_, channel_, &message, s.timeUsec, bias,
                                                     s.executionTimeUs, s.flags, s.estimator);
    return finish(message, buffer, capacity);
}

}  // namespace strapdown
