// MAVLink 2 frames of what the device publishes, packed into a caller's buffer (no heap). The
// conventions are converted here (frame_conventions.hpp); the generated MAVLink headers stay
// inside the .cpp, so nothing else depends on them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/quaternion.hpp"

namespace strapdown {

constexpr size_t kMaximumFrameLength = 280;  // MAVLINK_MAX_PACKET_LEN, signature included

// One estimator output, in Strapdown's conventions.
struct AttitudeSample {
    uint64_t timeUsec;              // device clock, since boot
    Vector4T<float> quaternion;     // q_EB (w, x, y, z), board (FLU) → ENU
    Vector3T<float> angularRate;    // rad/s, board frame, bias removed
    Vector3T<float> gyroscopeBias;  // rad/s, board frame
    float executionTimeUs;          // the estimator step's duration on the device
    uint16_t flags;                 // estimator_flags.hpp
    uint8_t estimator;              // STRAPDOWN_ESTIMATOR (0 MEKF, 1 AQUA-KF)
};

class TelemetryFrames {
public:
    // `channel` is the MAVLink channel (one per link) whose sequence numbers the frames take.
    TelemetryFrames(uint8_t systemId, uint8_t componentId, uint8_t channel);

    // Each returns the frame's length in `buffer` (capacity ≥ kMaximumFrameLength), or 0 if too small.
    size_t heartbeat(uint8_t* buffer, size_t capacity, uint8_t systemStatus) const;
    size_t attitudeQuaternion(const AttitudeSample& sample, uint8_t* buffer, size_t capacity) const;
    size_t attitude(const AttitudeSample& sample, uint8_t* buffer, size_t capacity) const;
    size_t estimatorStatus(const AttitudeSample& sample, uint8_t* buffer, size_t capacity) const;

private:
    uint8_t systemId_;
    uint8_t componentId_;
    uint8_t channel_;
};

}  // namespace strapdown
