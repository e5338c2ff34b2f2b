// A received MAVLink message as the application handles it: which message, from whom, and its
// payload, wherever the build's receiver keeps it (MAVLink's own parser, or the small one of the
// builds without signing: firmware/app/signing/<mavlink|none>/frame_receiver.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace strapdown {

struct ReceivedFrame {
    uint32_t messageId;
    uint8_t systemId;
    uint8_t componentId;
    uint8_t length;          // payload bytes at `payload` (MAVLink 2 does not send trailing zeros)
    const uint8_t* payload;  // valid until the receiver is given its next byte
};

// The payload into mavgen's struct of the message (its wire layout), the bytes not sent as zeros:
// what mavgen's mavlink_msg_*_decode do, from a ReceivedFrame. The copying is out of line
// (decodePayload, received_frame.cpp), one copy for every message type.
void decodePayload(const ReceivedFrame& frame, void* out, size_t size);
template <typename Payload>
void decode(const ReceivedFrame& frame, Payload& out) {
    decodePayload(frame, &out, sizeof out);
}

}  // namespace strapdown
