#include "app/outbox.hpp"

#include <cstddef>
#include <cstring>

#include "protocol/telemetry_frames.hpp"

namespace strapdown {

void Outbox::send(const uint8_t* frame, size_t length) {
    if (length == 0) return;
    const size_t written = link_.write(frame, length);
    if (written < length) bytesDropped_ += uint32_t(length - written);
}

void Outbox::sendPayload(uint8_t* frame, size_t capacity, uint32_t messageId, uint8_t crcExtra, const void* payload,
                         size_t length) {
    send(frame, frames_.pack(frame, capacity, messageId, crcExtra, payload, length));
}

void Outbox::statusText(uint8_t severity, const void* text, size_t length, bool readOnly) {
    // MAVLink 2 chunks a text longer than one frame's 50 characters: frames with one non-zero `id`
    // and `chunk_seq` 0, 1, …; a chunk shorter than 50 (NUL-terminated) ends it — an empty one when
    // the text fills its last chunk exactly. A text of one frame keeps id 0 ("the only chunk").
    constexpr size_t kChunk = MAVLINK_MSG_STATUSTEXT_FIELD_TEXT_LEN;
    uint16_t id = 0;
    if (length > kChunk) {
        if (++statusTextId_ == 0) statusTextId_ = 1;
        id = statusTextId_;
    }
    // Each chunk's payload is written where the frame holds it (packFrame leaves it in place), field
    // by field at mavgen's offsets: no mavlink_statustext_t beside the frame on the stack, under
    // which the deepest path of the smallest board (a refused PARAM_SET's text) ran.
    uint8_t frame[frameLength(sizeof(mavlink_statustext_t))];
    uint8_t* const payload = frame + kFrameHeaderLength;
    for (uint8_t seq = 0;; ++seq) {
        const size_t offset = size_t(seq) * kChunk;
        std::memset(payload, 0, sizeof(mavlink_statustext_t));
        payload[offsetof(mavlink_statustext_t, severity)] = severity;
        payload[offsetof(mavlink_statustext_t, id)] = uint8_t(id);  // little-endian, as the wire
        payload[offsetof(mavlink_statustext_t, id) + 1] = uint8_t(id >> 8);
        payload[offsetof(mavlink_statustext_t, chunk_seq)] = seq;
        char* const chunk = reinterpret_cast<char*>(payload + offsetof(mavlink_statustext_t, text));
        if (offset < length) {
            const char* part = static_cast<const char*>(text) + offset;
            if (readOnly)
                readOnlyTextCopy(chunk, reinterpret_cast<const ReadOnlyText*>(part), kChunk);
            else  // up to the NUL: the chunk is zero already (the memset above), so no padding
                for (size_t i = 0; i < kChunk && part[i] != '\0'; ++i) chunk[i] = part[i];
        }
        sendPayload(frame, sizeof frame, SD_MESSAGE(STATUSTEXT), payload, sizeof(mavlink_statustext_t));
        if (id == 0 || offset + kChunk > length) break;  // this chunk held the end (or a NUL after it)
    }
}

}  // namespace strapdown
