#include "app/message_signing.hpp"

#include <cstring>

#include "protocol/telemetry_frames.hpp"

// MAVLink's signing of one frame. Declared here for the builds whose MAVLink helpers are compiled
// once (MAVLINK_SEPARATE_HELPERS, the AVR: protocol.h declares no signing helper there; defined in
// firmware/platform/avr/mavlink_helpers.cpp); elsewhere this repeats the header's declaration.
MAVLINK_HELPER uint8_t mavlink_sign_packet(mavlink_signing_t* signing, uint8_t signature[MAVLINK_SIGNATURE_BLOCK_LEN],
                                           const uint8_t* header, uint8_t header_len, const uint8_t* packet,
                                           uint8_t packet_len, const uint8_t crc[2]);

namespace strapdown {
namespace {

// The signature of a frame packed with the signed flag (packFrame): SHA-256 of the secret key,
// the header, payload, CRC, link id and timestamp (MAVLink's mavlink_sign_packet).
void signFrame(uint8_t channel, uint8_t* frame, size_t length) {
    mavlink_status_t* status = mavlink_get_channel_status(channel);
    const uint8_t payloadLength = frame[1];
    mavlink_sign_packet(status->signing, frame + length, frame, uint8_t(kFrameHeaderLength), frame + kFrameHeaderLength,
                        payloadLength, frame + kFrameHeaderLength + payloadLength);
}

}  // namespace

bool MessageSigning::acceptUnsigned(const mavlink_status_t* status, uint32_t messageId) {
    if (messageId == MAVLINK_MSG_ID_HEARTBEAT) return true;
    // `signing` is the first member of a standard-layout State: the two addresses are one (the
    // compiler's trait: the AVR's std shim has no <type_traits>).
    static_assert(__is_standard_layout(State), "State must be standard-layout");
    ++reinterpret_cast<State*>(status->signing)->refusedFrames;
    return false;
}

void MessageSigning::apply(bool enabled, const Key& key, uint64_t keptTimestamp, uint8_t channel, uint64_t nowUs) {
    mavlink_status_t* status = mavlink_get_channel_status(channel);
    if (!enabled) {
        status->signing = nullptr;
        status->signing_streams = nullptr;
        return;
    }
    std::memset(&state_.signing, 0, sizeof state_.signing);
    std::memset(&state_.streams, 0, sizeof state_.streams);
    state_.signing.flags = MAVLINK_SIGNING_FLAG_SIGN_OUTGOING;
    state_.signing.link_id = channel;
    state_.signing.timestamp = keptTimestamp;
    static_assert(sizeof key == sizeof state_.signing.secret_key, "a 32-byte key");
    std::memcpy(state_.signing.secret_key, key, sizeof state_.signing.secret_key);
    state_.signing.accept_unsigned_callback = acceptUnsigned;
    baseUs_ = nowUs;
    setFrameSigner(signFrame);
    status->signing = &state_.signing;
    status->signing_streams = &state_.streams;
}

void MessageSigning::advance(uint64_t keptTimestamp, uint64_t nowUs) {
    const uint64_t now = keptTimestamp + (nowUs - baseUs_) / 10u;
    if (now > state_.signing.timestamp) state_.signing.timestamp = now;
}

SigningSetup MessageSigning::setup(const mavlink_setup_signing_t& request, bool wired, uint8_t& enabled, Key& key,
                                   uint64_t& keptTimestamp) {
    if (!wired) return SigningSetup::Refused;
    bool any = false;
    for (uint8_t b : request.secret_key) any = any || b != 0;
    enabled = any ? 1 : 0;
    static_assert(sizeof key == sizeof request.secret_key, "a 32-byte key");
    std::memcpy(key, request.secret_key, sizeof key);
    keptTimestamp = request.initial_timestamp;
    return any ? SigningSetup::On : SigningSetup::Off;
}

}  // namespace strapdown
