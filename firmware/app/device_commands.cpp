#include "app/device_commands.hpp"

#include <cstdint>
#include <cstring>

#include "device_extras.hpp"  // this build's: firmware/app/extras/<full|minimal>/, on the include path
#include "protocol/mavlink.hpp"

namespace strapdown {
namespace {
constexpr DeviceCommand refuse(uint8_t result) { return {DeviceAction::None, result}; }
constexpr DeviceCommand perform(DeviceAction action) { return {action, MAV_RESULT_ACCEPTED}; }

uint32_t bitsOf(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return bits;
}

// `param == whole`, for a whole number other than zero, as a comparison of their bits: an IEEE 754
// number other than ±0 and NaN has one encoding, and NaN equals nothing, so the two are the same
// test — in integers (on the AVR a float comparison is a libgcc call with both operands loaded).
bool equals(uint32_t paramBits, float whole) { return paramBits == bitsOf(whole); }
}  // namespace

DeviceCommand deviceCommand(uint16_t command, float param1) {
    const uint32_t bits = bitsOf(param1);
    const bool zero = (bits << 1) == 0;  // +0 or −0: param1 == 0.0f
    switch (command) {
        case MAV_CMD_PREFLIGHT_STORAGE:
            if (zero) return perform(DeviceAction::LoadSettings);
            if (equals(bits, 1.0f)) return perform(DeviceAction::SaveSettings);
            if (equals(bits, 2.0f)) return perform(DeviceAction::ResetSettings);
            return refuse(MAV_RESULT_DENIED);
        case MAV_CMD_PREFLIGHT_CALIBRATION:
            if (equals(bits, 1.0f)) return perform(DeviceAction::CalibrateGyroscope);
            // MAVLink's "3: gyro temperature calibration": a capture, or the fit of the one running.
            if (equals(bits, 3.0f)) return perform(DeviceAction::CalibrateGyroscopeTemperature);
            return refuse(MAV_RESULT_UNSUPPORTED);  // accelerometer and magnetometer: fitted on the host
        case MAV_CMD_REQUEST_MESSAGE:
            if (equals(bits, float(MAVLINK_MSG_ID_AUTOPILOT_VERSION))) return perform(DeviceAction::SendVersion);
            if (DeviceExtras::kProtocolVersion && equals(bits, float(MAVLINK_MSG_ID_PROTOCOL_VERSION)))
                return perform(DeviceAction::SendProtocolVersion);
            return perform(DeviceAction::SendStream);  // UNSUPPORTED if the board has no such stream
        case MAV_CMD_REQUEST_PROTOCOL_VERSION:
            if (!DeviceExtras::kProtocolVersion) return refuse(MAV_RESULT_UNSUPPORTED);
            return perform(DeviceAction::SendProtocolVersion);
        case MAV_CMD_GET_MESSAGE_INTERVAL:
            if (!DeviceExtras::kMessageIntervalReply) return refuse(MAV_RESULT_UNSUPPORTED);
            return perform(DeviceAction::SendMessageInterval);
        case MAV_CMD_STRAPDOWN_RESET_ESTIMATOR:
            return perform(DeviceAction::ResetEstimator);
        case MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN:
            if (equals(bits, 1.0f)) return perform(DeviceAction::Reboot);
            return refuse(MAV_RESULT_DENIED);
        default:
            return refuse(MAV_RESULT_UNSUPPORTED);
    }
}

}  // namespace strapdown
