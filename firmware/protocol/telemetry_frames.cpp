#include "protocol/telemetry_frames.hpp"

#include "protocol/mavlink.hpp"

#include "protocol/frame_conventions.hpp"

#include <checksum.h>  // MAVLink's CRC (mavlink_helpers.h includes it, which the AVR build keeps to one file)

#include <cstddef>
#include <cstring>
#include <new>

namespace strapdown {

TelemetryFrames::TelemetryFrames(uint8_t systemId, uint8_t componentId, uint8_t channel)
    : systemId_(systemId), componentId_(componentId), channel_(channel) {}

namespace {
FrameSigner g_signer = nullptr;
}  // namespace

void setFrameSigner(FrameSigner signer) { g_signer = signer; }

// Out of line: three frames take it, and inlined in each (link-time optimisation) it was three copies.
// In 32-bit arithmetic: a 64-bit division is the largest of libgcc's routines on the AVR, and 64-bit
// shifts cost it 256 bytes here. With us = high·2^32 + low and high = 1000·a + b (b < 1000),
// ⌊us/1000⌋ = a·2^32 + ⌊(b·2^32 + low)/1000⌋, whose first term vanishes modulo 2^32 and whose second
// is below 2^32: the long division by 1000 of b and the two 16-bit digits of low, each step a 32-bit
// division (the remainder < 1000: no overflow). Below 2^32 µs (71 minutes of uptime) one division.
[[gnu::noinline]] uint32_t millisecondsOf(uint64_t us) {
    const uint32_t high = uint32_t(us >> 32), low = uint32_t(us);
    if (high == 0) return low / 1000u;
    uint32_t remainder = high % 1000u, quotient = 0;
    for (int shift = 16; shift >= 0; shift -= 16) {
        const uint32_t part = remainder << 16 | uint16_t(low >> shift);
        quotient = quotient << 16 | part / 1000u;
        remainder = part % 1000u;
    }
    return quotient;
}

// MAVLink 2 framing (mavlink.io, "Packet Serialization"), what mavgen's pack functions and
// mavlink_finalize_message do, but from the payload struct straight into `buffer`: no 291-byte
// mavlink_message_t on the way (the AVR's stack has no room for one under every sender).
size_t packFrame(uint8_t* buffer, size_t capacity, uint8_t systemId, uint8_t componentId, uint8_t channel,
                 uint32_t messageId, uint8_t crcExtra, const void* payload, size_t length) {
    mavlink_status_t* status = mavlink_get_channel_status(channel);
    const bool sign = g_signer != nullptr && status->signing != nullptr &&
                      (status->signing->flags & MAVLINK_SIGNING_FLAG_SIGN_OUTGOING) != 0;
    const uint8_t* bytes = static_cast<const uint8_t*>(payload);
    size_t n = length;  // MAVLink 2 drops the payload's trailing zeros, keeping one byte at least
    while (n > 1 && bytes[n - 1] == 0) --n;
    const size_t unsignedLength = kFrameHeaderLength + n + 2;
    if (capacity < unsignedLength + (sign ? MAVLINK_SIGNATURE_BLOCK_LEN : 0)) return 0;
    buffer[0] = MAVLINK_STX;
    buffer[1] = uint8_t(n);
    buffer[2] = sign ? MAVLINK_IFLAG_SIGNED : 0;  // incompat_flags
    buffer[3] = 0;                                 // compat_flags
    buffer[4] = status->current_tx_seq++;
    buffer[5] = systemId;
    buffer[6] = componentId;
    buffer[7] = uint8_t(messageId);
    buffer[8] = uint8_t(messageId >> 8);
    buffer[9] = uint8_t(messageId >> 16);
    if (bytes != buffer + kFrameHeaderLength) std::memcpy(buffer + kFrameHeaderLength, bytes, n);  // else in place already
    // CRC-16/MCRF4XX of everything after the start byte, then the message's CRC extra: the extra
    // put where the CRC goes, so that one pass takes all of them (one copy of the CRC's step in the
    // program, not three: on the AVR some 50 bytes); the CRC then overwrites it.
    buffer[kFrameHeaderLength + n] = crcExtra;
    const uint16_t crc = crc_calculate(buffer + 1, uint16_t(kFrameHeaderLength - 1 + n + 1));
    buffer[kFrameHeaderLength + n] = uint8_t(crc);
    buffer[kFrameHeaderLength + n + 1] = uint8_t(crc >> 8);
    if (!sign) return unsignedLength;
    g_signer(channel, buffer, unsignedLength);
    return unsignedLength + MAVLINK_SIGNATURE_BLOCK_LEN;
}

// Returns the frame of a message of this file's telemetry: the payload struct `p` of MAVLink
// message NAME, which fits a buffer of kTelemetryFrameLength (what the application gives them).
// The id and CRC extra of MAVLink message NAME, for pack().
#define SD_MESSAGE_ID(NAME) MAVLINK_MSG_ID_##NAME, MAVLINK_MSG_ID_##NAME##_CRC

#define SD_PACK(NAME, p)                                                                                         \
    static_assert(sizeof(p) <= kLargestTelemetryPayload, "a telemetry payload larger than kLargestTelemetryPayload"); \
    return pack(buffer, capacity, MAVLINK_MSG_ID_##NAME, MAVLINK_MSG_ID_##NAME##_CRC, &(p), sizeof(p))

namespace {
// The payload of a frame, zeroed. Where the payload struct has alignment 1 (the AVR, which aligns
// nothing) it is built where the frame holds it (at kFrameHeaderLength), so that pack() finds it in
// place: no copy of the struct on the stack beside the frame, and no copying it in (on the AVR a
// stack frame over 63 bytes costs each access two more instructions). Elsewhere (mavgen's structs
// are aligned, the frame's payload is not) a local, which pack() copies into the frame.
template <typename Payload, bool InPlace = alignof(Payload) == 1>
class FramePayload {
public:
    explicit FramePayload(uint8_t* buffer) : payload_(new (buffer + kFrameHeaderLength) Payload{}) {}
    Payload* operator->() { return payload_; }
    Payload& operator*() { return *payload_; }

private:
    Payload* payload_;
};

template <typename Payload>
class FramePayload<Payload, false> {
public:
    explicit FramePayload(uint8_t*) {}
    Payload* operator->() { return &payload_; }
    Payload& operator*() { return payload_; }

private:
    Payload payload_{};
};
}  // namespace

// Declares `p`, the FramePayload of mavgen's struct TYPE in `buffer`; returns 0 if `capacity`
// cannot hold its frame (checked before anything is written).
#define SD_PAYLOAD(TYPE, p)                              \
    if (capacity < frameLength(sizeof(TYPE))) return 0; \
    FramePayload<TYPE> p(buffer)

[[gnu::noinline]] size_t TelemetryFrames::pack(uint8_t* buffer, size_t capacity, uint32_t messageId, uint8_t crcExtra,
                                               const void* payload, size_t length) const {
    return packFrame(buffer, capacity, systemId_, componentId_, channel_, messageId, crcExtra, payload, length);
}

size_t TelemetryFrames::heartbeat(uint8_t* buffer, size_t capacity, uint8_t systemStatus) const {
    // A vehicle's autopilot (INVALID is what non-vehicles, ground stations among them, declare):
    // MAVProxy, MAVSDK and QGroundControl take the board as their vehicle from this field.
    SD_PAYLOAD(mavlink_heartbeat_t, p);
    p->type = MAV_TYPE_GENERIC;
    p->autopilot = MAV_AUTOPILOT_GENERIC;
    p->system_status = systemStatus;
    p->mavlink_version = MAVLINK_VERSION;
    SD_PACK(HEARTBEAT, *p);
}

namespace {
// A vector in the board's FLU axes as the three floats of a payload in FRD (toFrd: y and z
// negated), written bytewise at `field`: one copy for the rates and the bias, no Eigen temporary.
// `toGauss`: a field in µT written in gauss (× 0.01, before the negation: the same float, since
// rounding is symmetric), here rather than through a scaled copy of the vector.
[[gnu::noinline]] void putFrd(uint8_t* field, const Vector3T<float>& flu, bool toGauss = false) {
    for (int axis = 0; axis < 3; ++axis, field += sizeof(float)) {
        float v = flu(axis);
        if (toGauss) v *= 0.01f;
        if (axis != 0) v = -v;
        std::memcpy(field, &v, sizeof v);
    }
}
}  // namespace

// ATTITUDE_QUATERNION and ATTITUDE alike: time_boot_ms, then the attitude (q1..q4, or roll, pitch
// and yaw) and the three rates, contiguous in both (asserted), the rest zero. One copy for both
// (they were two of the same steps), written where the frame holds the payload by memcpy at
// mavgen's offsets, so in place on every target (no field is written through a misaligned struct).
[[gnu::noinline]] size_t TelemetryFrames::attitudeFrame(bool asQuaternion, uint64_t timeUsec, const Vector4T<float>& quaternion,
                                                      const Vector3T<float>& rate, uint8_t* buffer, size_t capacity) const {
    static_assert(offsetof(mavlink_attitude_quaternion_t, time_boot_ms) == 0 && offsetof(mavlink_attitude_t, time_boot_ms) == 0 &&
                      offsetof(mavlink_attitude_quaternion_t, q1) == 4 && offsetof(mavlink_attitude_t, roll) == 4,
                  "ATTITUDE_QUATERNION and ATTITUDE start with time_boot_ms, then the attitude");
    static_assert(offsetof(mavlink_attitude_quaternion_t, q4) - offsetof(mavlink_attitude_quaternion_t, q1) == 3 * sizeof(float) &&
                      offsetof(mavlink_attitude_quaternion_t, rollspeed) == offsetof(mavlink_attitude_quaternion_t, q4) + sizeof(float) &&
                      offsetof(mavlink_attitude_quaternion_t, yawspeed) - offsetof(mavlink_attitude_quaternion_t, rollspeed) ==
                          2 * sizeof(float),
                  "ATTITUDE_QUATERNION's quaternion and rates are contiguous");
    static_assert(offsetof(mavlink_attitude_t, yaw) - offsetof(mavlink_attitude_t, roll) == 2 * sizeof(float) &&
                      offsetof(mavlink_attitude_t, rollspeed) == offsetof(mavlink_attitude_t, yaw) + sizeof(float) &&
                      offsetof(mavlink_attitude_t, yawspeed) - offsetof(mavlink_attitude_t, rollspeed) == 2 * sizeof(float),
                  "ATTITUDE's angles and rates are contiguous");
    static_assert(sizeof(mavlink_attitude_quaternion_t) <= kLargestTelemetryPayload, "a telemetry payload larger than kLargestTelemetryPayload");
    const size_t length = asQuaternion ? sizeof(mavlink_attitude_quaternion_t) : sizeof(mavlink_attitude_t);
    if (capacity < frameLength(length)) return 0;
    uint8_t* const payload = buffer + kFrameHeaderLength;
    std::memset(payload, 0, length);  // repr_offset_q: none (zeros)
    const uint32_t timeBootMs = millisecondsOf(timeUsec);
    std::memcpy(payload, &timeBootMs, sizeof timeBootMs);
    Vector4T<float> attitude = toNedFrd<float>(quaternion);
    size_t attitudeBytes = 4 * sizeof(float);
    if (!asQuaternion) {  // roll, pitch, yaw
        const Vector3T<float> euler = quat::toEulerZYX<float>(attitude);
        std::memcpy(attitude.data(), euler.data(), 3 * sizeof(float));
        attitudeBytes = 3 * sizeof(float);
    }
    std::memcpy(payload + 4, attitude.data(), attitudeBytes);
    putFrd(payload + 4 + attitudeBytes, rate);
    // One call, its id and CRC extra chosen (two calls were two sets of their six arguments).
    static_assert(MAVLINK_MSG_ID_ATTITUDE_QUATERNION < 256 && MAVLINK_MSG_ID_ATTITUDE < 256, "8-bit message ids");
    const uint8_t id = asQuaternion ? uint8_t(MAVLINK_MSG_ID_ATTITUDE_QUATERNION) : uint8_t(MAVLINK_MSG_ID_ATTITUDE);
    const uint8_t crcExtra = asQuaternion ? uint8_t(MAVLINK_MSG_ID_ATTITUDE_QUATERNION_CRC) : uint8_t(MAVLINK_MSG_ID_ATTITUDE_CRC);
    return pack(buffer, capacity, id, crcExtra, payload, length);
}

size_t TelemetryFrames::attitudeQuaternion(uint64_t timeUsec, const Vector4T<float>& quaternion, const Vector3T<float>& rate,
                                           uint8_t* buffer, size_t capacity) const {
    return attitudeFrame(true, timeUsec, quaternion, rate, buffer, capacity);
}

size_t TelemetryFrames::attitude(uint64_t timeUsec, const Vector4T<float>& quaternion, const Vector3T<float>& rate,
                                 uint8_t* buffer, size_t capacity) const {
    return attitudeFrame(false, timeUsec, quaternion, rate, buffer, capacity);
}

size_t TelemetryFrames::estimatorStatus(uint64_t timeUsec, const EstimatorOutput& s, float executionTimeUs, uint8_t* buffer,
                                        size_t capacity) const {
    SD_PAYLOAD(mavlink_strapdown_estimator_status_t, p);
    p->time_usec = timeUsec;
    static_assert(sizeof p->gyro_bias == 3 * sizeof(float), "STRAPDOWN_ESTIMATOR_STATUS's gyro_bias: x, y, z");
    putFrd(reinterpret_cast<uint8_t*>(&*p) + offsetof(mavlink_strapdown_estimator_status_t, gyro_bias), s.gyroscopeBias);
    p->execution_time = executionTimeUs;
    p->flags = s.flags;
    p->estimator = s.estimator;
    SD_PACK(STRAPDOWN_ESTIMATOR_STATUS, *p);
}

namespace {
// RAW_IMU/SCALED_IMU temperature: cdegC, where 0 means "not provided" (so 0.00 °C is sent as 0.01).
// The tests on the float's bits, not libgcc comparisons (a call each on the AVR): NaN is an
// exponent of all ones with a mantissa not zero; the half away from zero is ±0.5 with c's sign
// (c + −0.5 is c − 0.5 exactly; for −0 it gives −0.5 where c >= 0 gave 0.5: both truncate to 0).
int16_t centidegrees(bool hasTemperature, float celsius) {
    uint32_t bits;
    std::memcpy(&bits, &celsius, sizeof bits);
    if (!hasTemperature || (bits & 0x7FFFFFFFu) > 0x7F800000u) return 0;  // none, or NaN
    const float c = celsius * 100.0f;
    std::memcpy(&bits, &c, sizeof bits);
    float half = 0.5f;
    uint32_t halfBits;
    std::memcpy(&halfBits, &half, sizeof halfBits);
    halfBits |= bits & 0x80000000u;
    std::memcpy(&half, &halfBits, sizeof half);
    const float r = c + half;
    const int16_t v = int16_t(r > 32767.0f ? 32767.0f : (r < -32767.0f ? -32767.0f : r));
    return v == 0 ? int16_t(1) : v;
}
}  // namespace

size_t TelemetryFrames::highresImu(uint64_t timeUsec, const Vector3T<float>& acc, const Vector3T<float>& gyr,
                                   const Vector3T<float>& mag, bool hasMag, uint8_t* buffer, size_t capacity,
                                   bool hasTemperature, float temperature) const {
    SD_PAYLOAD(mavlink_highres_imu_t, p);
    static_assert(offsetof(mavlink_highres_imu_t, zmag) - offsetof(mavlink_highres_imu_t, xacc) == 8 * sizeof(float),
                  "HIGHRES_IMU's nine fields follow one another");
    p->time_usec = timeUsec;
    // The nine fields (mavgen's order: x, y, z of the accelerometer, the gyroscope, the
    // magnetometer), each in FRD (toFrd: y and z negated) and the field in gauss (µT × 0.01),
    // written where the frame holds them.
    uint8_t* const field = reinterpret_cast<uint8_t*>(&*p) + offsetof(mavlink_highres_imu_t, xacc);
    putFrd(field, acc);
    putFrd(field + 3 * sizeof(float), gyr);
    putFrd(field + 6 * sizeof(float), mag, true);
    // fields_updated: acc (bits 0-2), gyro (3-5), and mag (6-8) when present.
    // and temperature (bit 12) when the IMU gave one (else the field stays zero, as the payload is).
    uint16_t updated = 0x3F;
    if (hasMag) updated |= 0x1C0;
    if (hasTemperature) {
        p->temperature = temperature;
        updated |= 0x1000;
    }
    p->fields_updated = updated;
    SD_PACK(HIGHRES_IMU, *p);
}

size_t TelemetryFrames::rawImu(uint64_t timeUsec, const int16_t acc[3], const int16_t gyr[3], const int16_t mag[3],
                               uint8_t* buffer, size_t capacity, bool hasTemperature, float temperature) const {
    SD_PAYLOAD(mavlink_raw_imu_t, p);
    p->time_usec = timeUsec;
    // x, y, z of each sensor follow one another in mavgen's layout: copied as three blocks.
    static_assert(offsetof(mavlink_raw_imu_t, zacc) - offsetof(mavlink_raw_imu_t, xacc) == 2 * sizeof(int16_t) &&
                      offsetof(mavlink_raw_imu_t, zgyro) - offsetof(mavlink_raw_imu_t, xgyro) == 2 * sizeof(int16_t) &&
                      offsetof(mavlink_raw_imu_t, zmag) - offsetof(mavlink_raw_imu_t, xmag) == 2 * sizeof(int16_t),
                  "RAW_IMU's axes are contiguous");
    uint8_t* const payload = reinterpret_cast<uint8_t*>(&*p);
    std::memcpy(payload + offsetof(mavlink_raw_imu_t, xacc), acc, 3 * sizeof(int16_t));
    std::memcpy(payload + offsetof(mavlink_raw_imu_t, xgyro), gyr, 3 * sizeof(int16_t));
    std::memcpy(payload + offsetof(mavlink_raw_imu_t, xmag), mag, 3 * sizeof(int16_t));
    p->temperature = centidegrees(hasTemperature, temperature);
    SD_PACK(RAW_IMU, *p);
}

size_t TelemetryFrames::scaledImu(uint64_t timeUsec, const int16_t acc[3], const int16_t gyr[3], const int16_t mag[3],
                                  float accSensitivity, float gyrSensitivity, float magSensitivity, uint8_t* buffer,
                                  size_t capacity, bool hasTemperature, float temperature) const {
    const auto clamp16 = [](float v) -> int16_t {
        const float r = v >= 0.0f ? v + 0.5f : v - 0.5f;  // nearest, not towards zero
        return int16_t(r > 32767.0f ? 32767.0f : (r < -32768.0f ? -32768.0f : r));
    };
    // The nine fields in a loop (x, y, z of the accelerometer, the gyroscope, the magnetometer:
    // mavgen's order), each (counts × sensitivity) × unit: m/s² → mg, rad/s → mrad/s, µT → mgauss.
    const int16_t* const counts[3] = {acc, gyr, mag};
    const float sensitivity[3] = {accSensitivity, gyrSensitivity, magSensitivity};
    int16_t scaled[9];
    for (int sensor = 0; sensor < 3; ++sensor) {
        const float unit = sensor == 0 ? 1000.0f / 9.80665f : (sensor == 1 ? 1000.0f : 10.0f);
        for (int axis = 0; axis < 3; ++axis)
            scaled[3 * sensor + axis] = clamp16(float(counts[sensor][axis]) * sensitivity[sensor] * unit);
    }
    SD_PAYLOAD(mavlink_scaled_imu_t, p);
    static_assert(offsetof(mavlink_scaled_imu_t, zmag) - offsetof(mavlink_scaled_imu_t, xacc) == 8 * sizeof(int16_t),
                  "SCALED_IMU's nine fields follow one another");
    p->time_boot_ms = millisecondsOf(timeUsec);
    std::memcpy(&p->xacc, scaled, sizeof scaled);
    p->temperature = centidegrees(hasTemperature, temperature);
    SD_PACK(SCALED_IMU, *p);
}

size_t TelemetryFrames::sysStatus(uint16_t loadPerMille, bool imuHealthy, bool hasMag, uint32_t dropRatePerMille,
                                  uint32_t rejectedFrames, uint32_t linkBytesRefused, uint32_t linkPacketsLost,
                                  uint8_t* buffer, size_t capacity) const {
    uint32_t present = MAV_SYS_STATUS_SENSOR_3D_GYRO | MAV_SYS_STATUS_SENSOR_3D_ACCEL | MAV_SYS_STATUS_AHRS;
    if (hasMag) present |= MAV_SYS_STATUS_SENSOR_3D_MAG;
    const auto saturated = [](uint32_t v) { return static_cast<uint16_t>(v > 65535 ? 65535 : v); };
    SD_PAYLOAD(mavlink_sys_status_t, p);
    p->onboard_control_sensors_present = present;
    p->onboard_control_sensors_enabled = present;
    p->onboard_control_sensors_health = imuHealthy ? present : (present & MAV_SYS_STATUS_AHRS);
    p->load = loadPerMille;
    p->current_battery = -1;
    p->battery_remaining = -1;
    p->drop_rate_comm = static_cast<uint16_t>(dropRatePerMille > 10000 ? 10000 : dropRatePerMille * 10);
    p->errors_comm = saturated(rejectedFrames);
    p->errors_count1 = saturated(linkBytesRefused);
    p->errors_count2 = saturated(linkPacketsLost);
    SD_PACK(SYS_STATUS, *p);
}

size_t TelemetryFrames::commandAck(uint16_t command, uint8_t result, uint8_t targetSystem, uint8_t targetComponent,
                                   uint8_t* buffer, size_t capacity) const {
    SD_PAYLOAD(mavlink_command_ack_t, p);
    p->command = command;
    p->result = result;
    p->target_system = targetSystem;
    p->target_component = targetComponent;
    SD_PACK(COMMAND_ACK, *p);
}

size_t TelemetryFrames::protocolVersion(uint8_t* buffer, size_t capacity) const {
    // MAVLink 2 only (200); no hash of the definitions is claimed (zeros: "not known").
    SD_PAYLOAD(mavlink_protocol_version_t, p);
    p->version = 200;
    p->min_version = 200;
    p->max_version = 200;
    SD_PACK(PROTOCOL_VERSION, *p);
}

size_t TelemetryFrames::messageInterval(uint16_t messageId, int32_t intervalUs, uint8_t* buffer, size_t capacity) const {
    SD_PAYLOAD(mavlink_message_interval_t, p);
    p->message_id = messageId;
    p->interval_us = intervalUs;
    SD_PACK(MESSAGE_INTERVAL, *p);
}

size_t TelemetryFrames::fileTransferNak(uint8_t targetSystem, uint8_t targetComponent, const uint8_t request[12],
                                        uint8_t* buffer, size_t capacity) const {
    // MAVLink FTP payload header (mavlink.io, "File Transfer Protocol"): seq_number (uint16), session,
    // opcode, size, req_opcode, burst_complete, padding, offset (uint32), then data. A NAK answers the
    // request's sequence number + 1 with opcode 129 and one byte of error: 7, UnknownCommand.
    // Only the payload's first 16 bytes (target_network, target_system, target_component, the FTP
    // header, the error) are not zero, and MAVLink 2 sends no trailing zeros: so only they are
    // built, not the message's 254 bytes.
    uint8_t out[3 + 12 + 1] = {};
    out[1] = targetSystem;
    out[2] = targetComponent;
    uint8_t* ftp = out + 3;
    const uint16_t seq = uint16_t(uint16_t(request[0] | request[1] << 8) + 1);
    ftp[0] = uint8_t(seq);
    ftp[1] = uint8_t(seq >> 8);
    ftp[2] = request[2];  // session
    ftp[3] = 129;         // Nak
    ftp[4] = 1;           // size of the data: the error code
    ftp[5] = request[3];  // the opcode refused
    ftp[12] = 7;          // UnknownCommand: this board has no file server
    SD_PACK(FILE_TRANSFER_PROTOCOL, out);
}

size_t TelemetryFrames::timesync(int64_t tc1, int64_t ts1, uint8_t* buffer, size_t capacity) const {
    SD_PAYLOAD(mavlink_timesync_t, p);
    p->tc1 = tc1;
    p->ts1 = ts1;
    SD_PACK(TIMESYNC, *p);
}

#undef SD_PACK
#undef SD_MESSAGE_ID

}  // namespace strapdown
