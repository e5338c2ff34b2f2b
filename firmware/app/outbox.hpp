// Where every frame the device application sends goes: MAVLink packed with the device's system,
// component and channel, written to the link, the bytes the link refused (congestion) counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

#include "ports/link.hpp"
#include "protocol/mavlink.hpp"
#include "protocol/telemetry_frames.hpp"
#include "read_only_data.hpp"  // this build's: firmware/app/read_only/<ram|flash>/, on the include path

// The id and CRC extra of MAVLink message NAME, for Outbox::send.
#define SD_MESSAGE(NAME) MAVLINK_MSG_ID_##NAME, MAVLINK_MSG_ID_##NAME##_CRC

namespace strapdown {

class Outbox {
public:
    Outbox(Link& link, uint8_t systemId, uint8_t componentId, uint8_t channel)
        : link_(link), frames_(systemId, componentId, channel) {}

    void send(const uint8_t* frame, size_t length);
    // A message from its payload struct (mavgen's mavlink_*_t), packed straight into a frame sized
    // for it (packFrame): `SD_MESSAGE(PARAM_VALUE)` gives the id and CRC extra.
    // The packing is out of line (sendPayload), one copy for every message type: only the frame's
    // size is the type's.
    // Always inline: a copy of it out of line per type (link-time optimisation made one for
    // PARAM_VALUE and one for AUTOPILOT_VERSION) was a second stack frame's set-up around the call.
    template <typename Payload>
    [[gnu::always_inline]] void send(uint32_t messageId, uint8_t crcExtra, const Payload& payload) {
        uint8_t frame[frameLength(sizeof(Payload))];
        sendPayload(frame, sizeof frame, messageId, crcExtra, &payload, sizeof payload);
    }
    // STATUSTEXT: a text longer than its 50 characters in chunks (id, chunk_seq), as MAVLink 2 has it.
    void statusText(uint8_t severity, const char* text) { statusText(severity, text, std::strlen(text), false); }
    // A fixed line, kept with the constant data (SD_TEXT: in flash on the AVR).
    void statusText(uint8_t severity, const ReadOnlyText* text) {
        statusText(severity, text, readOnlyLength(text), true);
    }

    // Whether a message addressed to `targetSystem` is ours (0: every system).
    bool addressedToUs(uint8_t targetSystem) const { return targetSystem == frames_.systemId() || targetSystem == 0; }

    uint8_t systemId() const { return frames_.systemId(); }
    uint8_t componentId() const { return frames_.componentId(); }
    uint8_t channel() const { return frames_.channel(); }
    // The telemetry frames of this device's system, component and channel (kept once, here).
    const TelemetryFrames& frames() const { return frames_; }
    Link& link() const { return link_; }
    uint32_t bytesDropped() const { return bytesDropped_; }

private:
    void sendPayload(uint8_t* frame, size_t capacity, uint32_t messageId, uint8_t crcExtra, const void* payload,
                     size_t length);
    void statusText(uint8_t severity, const void* text, size_t length, bool readOnly);

    Link& link_;
    TelemetryFrames frames_;
    uint32_t bytesDropped_ = 0;
    uint16_t statusTextId_ = 0;  // the id of the last text sent in chunks
};

}  // namespace strapdown
