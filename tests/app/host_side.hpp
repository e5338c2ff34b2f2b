// The host's side of the application tests: the board's configuration with the simulated IMU's
// sensitivities, frames sent to the application over a QueueLink and the frames it answered,
// parsed on a channel of the host's own (the application speaks on channel 0).
#pragma once

#include <vector>

#include "app/device_application.hpp"
#include "fake_platform.hpp"
#include "platform/posix/simulated_imu.hpp"
#include "protocol/mavlink.hpp"

namespace strapdown_test {

constexpr uint8_t kHostChannel = 2;

inline strapdown::DeviceConfig testConfig() {
    strapdown::DeviceConfig config;
    config.defaults.accelerometerSensitivity = strapdown::kSimAccelerometerSensitivity;
    config.defaults.gyroscopeSensitivity = strapdown::kSimGyroscopeSensitivity;
    config.defaults.magnetometerSensitivity = strapdown::kSimMagnetometerSensitivity;
    return config;
}

// What the application sent since the last call, parsed (and the link's record of it cleared).
inline std::vector<mavlink_message_t> received(QueueLink& link) {
    std::vector<mavlink_message_t> out;
    mavlink_message_t message;
    mavlink_status_t status;
    for (uint8_t byte : link.sent)
        if (mavlink_parse_char(kHostChannel, byte, &message, &status) == MAVLINK_FRAMING_OK) out.push_back(message);
    link.sent.clear();
    return out;
}

inline void hostSends(QueueLink& link, const mavlink_message_t& message) {
    uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
    const uint16_t n = mavlink_msg_to_send_buffer(buffer, &message);
    link.incoming.insert(link.incoming.end(), buffer, buffer + n);
}

}  // namespace strapdown_test
