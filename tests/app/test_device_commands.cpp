#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "app/device_commands.hpp"
#include "protocol/mavlink.hpp"

using namespace strapdown;

namespace {
bool asks(uint16_t command, float param1, DeviceAction action) {
    const DeviceCommand c = deviceCommand(command, param1);
    return c.action == action && c.result == MAV_RESULT_ACCEPTED;
}
bool refused(uint16_t command, float param1, uint8_t result) {
    const DeviceCommand c = deviceCommand(command, param1);
    return c.action == DeviceAction::None && c.result == result;
}
}  // namespace

TEST_CASE("the commands map to the device's actions, by their first parameter") {
    CHECK(asks(MAV_CMD_PREFLIGHT_STORAGE, 0.0f, DeviceAction::LoadSettings));
    CHECK(asks(MAV_CMD_PREFLIGHT_STORAGE, 1.0f, DeviceAction::SaveSettings));
    CHECK(asks(MAV_CMD_PREFLIGHT_STORAGE, 2.0f, DeviceAction::ResetSettings));
    CHECK(refused(MAV_CMD_PREFLIGHT_STORAGE, 3.0f, MAV_RESULT_DENIED));
    CHECK(asks(MAV_CMD_PREFLIGHT_CALIBRATION, 1.0f, DeviceAction::CalibrateGyroscope));
    CHECK(asks(MAV_CMD_PREFLIGHT_CALIBRATION, 3.0f, DeviceAction::CalibrateGyroscopeTemperature));
    CHECK(refused(MAV_CMD_PREFLIGHT_CALIBRATION, 2.0f, MAV_RESULT_UNSUPPORTED));
    CHECK(refused(MAV_CMD_PREFLIGHT_CALIBRATION, 0.0f, MAV_RESULT_UNSUPPORTED));
    CHECK(asks(MAV_CMD_REQUEST_MESSAGE, float(MAVLINK_MSG_ID_AUTOPILOT_VERSION), DeviceAction::SendVersion));
    CHECK(asks(MAV_CMD_REQUEST_MESSAGE, float(MAVLINK_MSG_ID_PROTOCOL_VERSION), DeviceAction::SendProtocolVersion));
    CHECK(asks(MAV_CMD_REQUEST_PROTOCOL_VERSION, 1.0f, DeviceAction::SendProtocolVersion));
    CHECK(asks(MAV_CMD_REQUEST_MESSAGE, float(MAVLINK_MSG_ID_HEARTBEAT), DeviceAction::SendStream));
    CHECK(asks(MAV_CMD_GET_MESSAGE_INTERVAL, float(MAVLINK_MSG_ID_ATTITUDE), DeviceAction::SendMessageInterval));
    CHECK(asks(MAV_CMD_STRAPDOWN_RESET_ESTIMATOR, 0.0f, DeviceAction::ResetEstimator));
    CHECK(asks(MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 1.0f, DeviceAction::Reboot));
    CHECK(refused(MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 2.0f, MAV_RESULT_DENIED));
    CHECK(refused(MAV_CMD_NAV_WAYPOINT, 0.0f, MAV_RESULT_UNSUPPORTED));
}

// deviceCommand compares param1 by its bits (device_commands.cpp): the same answers as the float
// comparisons `param1 == n` of the MAVLink command's definition, for the values either could
// disagree on — both zeros, NaN, the infinities, denormals, the floats next to each whole number.
TEST_CASE("a command's first parameter is matched as the float comparison param1 == n would") {
    const auto byFloat = [](uint16_t command, float p) -> DeviceAction {
        switch (command) {
            case MAV_CMD_PREFLIGHT_STORAGE:
                return p == 0.0f ? DeviceAction::LoadSettings
                       : p == 1.0f ? DeviceAction::SaveSettings
                       : p == 2.0f ? DeviceAction::ResetSettings
                                   : DeviceAction::None;
            case MAV_CMD_PREFLIGHT_CALIBRATION:
                return p == 1.0f ? DeviceAction::CalibrateGyroscope
                       : p == 3.0f ? DeviceAction::CalibrateGyroscopeTemperature
                                   : DeviceAction::None;
            case MAV_CMD_REQUEST_MESSAGE:
                return p == float(MAVLINK_MSG_ID_AUTOPILOT_VERSION)  ? DeviceAction::SendVersion
                       : p == float(MAVLINK_MSG_ID_PROTOCOL_VERSION) ? DeviceAction::SendProtocolVersion
                                                                     : DeviceAction::SendStream;
            default:  // MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN
                return p == 1.0f ? DeviceAction::Reboot : DeviceAction::None;
        }
    };
    std::vector<float> values = {0.0f, -0.0f, std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::quiet_NaN(),
                                 std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                                 std::numeric_limits<float>::denorm_min(), -std::numeric_limits<float>::denorm_min(),
                                 std::numeric_limits<float>::min(), std::numeric_limits<float>::max()};
    for (const float whole : {1.0f, 2.0f, 3.0f, float(MAVLINK_MSG_ID_AUTOPILOT_VERSION), float(MAVLINK_MSG_ID_PROTOCOL_VERSION)})
        for (const float v : {whole, -whole}) {
            values.push_back(v);
            values.push_back(std::nextafter(v, 0.0f));
            values.push_back(std::nextafter(v, 2.0f * v));
        }
    for (const uint16_t command : {uint16_t(MAV_CMD_PREFLIGHT_STORAGE), uint16_t(MAV_CMD_PREFLIGHT_CALIBRATION),
                                   uint16_t(MAV_CMD_REQUEST_MESSAGE), uint16_t(MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN)})
        for (const float v : values) {
            CAPTURE(command);
            CAPTURE(v);
            CHECK(deviceCommand(command, v).action == byFloat(command, v));
        }
}
