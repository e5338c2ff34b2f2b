// MAVLink 2 frames of what the device publishes, packed into a caller's buffer (no heap). The
// conventions are converted here (frame_conventions.hpp); the generated MAVLink headers stay
// inside the .cpp, so nothing else depends on them.
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/quaternion.hpp"

namespace strapdown {

constexpr size_t kMaximumFrameLength = 280;  // MAVLINK_MAX_PACKET_LEN, signature included
constexpr size_t kFrameHeaderLength = 10;   // MAVLink 2: start byte to message id
// The longest frame of a message whose payload is `payloadLength` bytes: header, payload, CRC, signature.
constexpr size_t frameLength(size_t payloadLength) { return kFrameHeaderLength + payloadLength + 2 + 13; }
// The largest payload of the messages TelemetryFrames packs (HIGHRES_IMU's 63 bytes, 64 where
// the host compiler pads mavgen's struct; checked against each in telemetry_frames.cpp), and a
// buffer that holds any of their frames.
constexpr size_t kLargestTelemetryPayload = 64;
constexpr size_t kTelemetryFrameLength = frameLength(kLargestTelemetryPayload);

// Packs a MAVLink 2 frame of message `messageId` (`crcExtra` its CRC extra, mavgen's
// MAVLINK_MSG_ID_*_CRC) from `payload`, the message's struct as mavgen lays it out (the wire's
// order; the boards are little-endian as the wire is), with the channel's next sequence number,
// signed when the channel's signing is on. Returns the frame's length, or 0 if `capacity` is too
// small for it. `payload` may already be in place, at `buffer` + kFrameHeaderLength.
size_t packFrame(uint8_t* buffer, size_t capacity, uint8_t systemId, uint8_t componentId, uint8_t channel,
                 uint32_t messageId, uint8_t crcExtra, const void* payload, size_t length);
// time_boot_ms of a time in µs: ⌊us / 1000⌋ modulo 2^32, exact for every uint64, in 32-bit
// arithmetic (a 64-bit division is a libgcc routine of 160 bytes on the AVR, which otherwise needs none).
uint32_t millisecondsOf(uint64_t us);
// Appends the signature (13 bytes) to the `length` bytes of a frame of `channel` whose signing is
// on. Set by who turns signing on (app/message_signing.cpp), so that a build without signing
// links no SHA-256.
using FrameSigner = void (*)(uint8_t channel, uint8_t* frame, size_t length);
void setFrameSigner(FrameSigner signer);

// One estimator output, in Strapdown's conventions: what the application keeps of a step (its
// time, duration and the rate with the bias removed follow from what it has already: the raw
// sample, the execution time, the compensated gyroscope; not kept twice).
struct EstimatorOutput {
    Vector4T<float> quaternion;     // q_EB (w, x, y, z), board (FLU) → ENU
    Vector3T<float> gyroscopeBias;  // rad/s, board frame
    uint16_t flags;                 // estimator_flags.hpp
    uint8_t estimator;              // STRAPDOWN_ESTIMATOR (0 MEKF, 1 AQUA-KF)
};

// An estimator output with its time, rate and duration (the host binding's frames for replays).
struct AttitudeSample : EstimatorOutput {
    uint64_t timeUsec;              // device clock, since boot
    Vector3T<float> angularRate;    // rad/s, board frame, bias removed
    float executionTimeUs;          // the estimator step's duration on the device
};

class TelemetryFrames {
public:
    // `channel` is the MAVLink channel (one per link) whose sequence numbers the frames take.
    TelemetryFrames(uint8_t systemId, uint8_t componentId, uint8_t channel);
    uint8_t systemId() const { return systemId_; }
    uint8_t componentId() const { return componentId_; }
    uint8_t channel() const { return channel_; }

    // Each returns the frame's length in `buffer` (at most frameLength(the payload)), or 0 if too small.
    size_t heartbeat(uint8_t* buffer, size_t capacity, uint8_t systemStatus) const;
    // `rate`: rad/s, board frame, bias removed.
    size_t attitudeQuaternion(uint64_t timeUsec, const Vector4T<float>& quaternion, const Vector3T<float>& rate,
                              uint8_t* buffer, size_t capacity) const;
    size_t attitude(uint64_t timeUsec, const Vector4T<float>& quaternion, const Vector3T<float>& rate, uint8_t* buffer,
                    size_t capacity) const;
    size_t estimatorStatus(uint64_t timeUsec, const EstimatorOutput& output, float executionTimeUs, uint8_t* buffer,
                           size_t capacity) const;
    size_t attitudeQuaternion(const AttitudeSample& sample, uint8_t* buffer, size_t capacity) const {
        return attitudeQuaternion(sample.timeUsec, sample.quaternion, sample.angularRate, buffer, capacity);
    }
    size_t attitude(const AttitudeSample& sample, uint8_t* buffer, size_t capacity) const {
        return attitude(sample.timeUsec, sample.quaternion, sample.angularRate, buffer, capacity);
    }
    size_t estimatorStatus(const AttitudeSample& sample, uint8_t* buffer, size_t capacity) const {
        return estimatorStatus(sample.timeUsec, sample, sample.executionTimeUs, buffer, capacity);
    }
    // The die temperature [°C] rides along where the message has a field for it: HIGHRES_IMU's
    // `temperature` (°C, fields_updated bit 12), RAW_IMU's and SCALED_IMU's (cdegC, 0 = none).
    // Calibrated sensors (a [m/s²], ω [rad/s], m [µT], board frame) as HIGHRES_IMU (FRD, gauss).
    size_t highresImu(uint64_t timeUsec, const Vector3T<float>& acc, const Vector3T<float>& gyr,
                      const Vector3T<float>& mag, bool hasMag, uint8_t* buffer, size_t capacity,
                      bool hasTemperature = false, float temperature = 0.0f) const;
    // Raw counts as RAW_IMU, in the board's own axes (for calibration, which works in those).
    size_t rawImu(uint64_t timeUsec, const int16_t acc[3], const int16_t gyr[3], const int16_t mag[3],
                  uint8_t* buffer, size_t capacity, bool hasTemperature = false, float temperature = 0.0f) const;
    // Nominally scaled but uncalibrated sensors (the raw counts × the IMU's nominal sensitivities
    // [(m/s²)/count, (rad/s)/count, µT/count]) as SCALED_IMU in mg, mrad/s and mgauss, in the
    // board's own axes like RAW_IMU.
    size_t scaledImu(uint64_t timeUsec, const int16_t acc[3], const int16_t gyr[3], const int16_t mag[3],
                     float accSensitivity, float gyrSensitivity, float magSensitivity, uint8_t* buffer,
                     size_t capacity, bool hasTemperature = false, float temperature = 0.0f) const;
    // SYS_STATUS: load in per mille of the loop's time budget; IMU health.
    // errors_comm carries the count of frames refused for their signature.
    // errors_count1: bytes the link refused (a full USB serial or radio queue); errors_count2:
    // packets it accepted and then lost (failed BLE notifications). Both saturate at 65535.
    size_t sysStatus(uint16_t loadPerMille, bool imuHealthy, bool hasMag, uint32_t dropRatePerMille,
                     uint32_t rejectedFrames, uint32_t linkBytesRefused, uint32_t linkPacketsLost, uint8_t* buffer,
                     size_t capacity) const;
    size_t commandAck(uint16_t command, uint8_t result, uint8_t targetSystem, uint8_t targetComponent,
                      uint8_t* buffer, size_t capacity) const;
    size_t timesync(int64_t tc1, int64_t ts1, uint8_t* buffer, size_t capacity) const;
    size_t protocolVersion(uint8_t* buffer, size_t capacity) const;  // PROTOCOL_VERSION: MAVLink 2
    // MESSAGE_INTERVAL: µs, −1 off, 0 not available (MAV_CMD_GET_MESSAGE_INTERVAL's answer).
    size_t messageInterval(uint16_t messageId, int32_t intervalUs, uint8_t* buffer, size_t capacity) const;
    // FILE_TRANSFER_PROTOCOL's NAK of the request whose payload starts with `request` (its 12-byte
    // header): the board serves no files, so a client falls back (MAVProxy: to PARAM_REQUEST_LIST) at once.
    size_t fileTransferNak(uint8_t targetSystem, uint8_t targetComponent, const uint8_t request[12], uint8_t* buffer,
                           size_t capacity) const;

    // packFrame with this device's system, component and channel: out of line, so that each frame
    // passes six arguments, not nine (on the AVR, some 12 bytes less per frame); the outbox's
    // other messages (STATUSTEXT, PARAM_VALUE, ...) are packed by it too.
    size_t pack(uint8_t* buffer, size_t capacity, uint32_t messageId, uint8_t crcExtra, const void* payload,
                size_t length) const;

private:
    // ATTITUDE_QUATERNION (`asQuaternion`) or ATTITUDE: the steps the two share, in one copy.
    size_t attitudeFrame(bool asQuaternion, uint64_t timeUsec, const Vector4T<float>& quaternion, const Vector3T<float>& rate,
                         uint8_t* buffer, size_t capacity) const;

    uint8_t systemId_;
    uint8_t componentId_;
    uint8_t channel_;
};

}  // namespace strapdown
