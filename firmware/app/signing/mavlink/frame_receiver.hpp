// The receiver of the builds with signing: MAVLink's own parser (mavlink_parse_char), which checks
// the signatures (message_signing.hpp), on the channel's one receive buffer (protocol/mavlink.hpp):
// the message is handled there, without a copy, before the next byte is parsed.
#pragma once

#include <cstdint>

#include "protocol/mavlink.hpp"
#include "protocol/received_frame.hpp"

namespace strapdown {

class FrameReceiver {
public:
    explicit FrameReceiver(uint8_t channel) : channel_(channel) {}

    // True when `byte` completed a valid frame, then described in `frame`.
    bool parse(uint8_t byte, ReceivedFrame& frame) {
        if (mavlink_parse_char(channel_, byte, nullptr, nullptr) != MAVLINK_FRAMING_OK) return false;
        const mavlink_message_t& message = m_mavlink_buffer[channel_];
        frame = ReceivedFrame{message.msgid, message.sysid, message.compid, message.len,
                              reinterpret_cast<const uint8_t*>(_MAV_PAYLOAD(&message))};
        return true;
    }

private:
    uint8_t channel_;
};

}  // namespace strapdown
