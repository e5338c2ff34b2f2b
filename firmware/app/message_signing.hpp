// MAVLink 2 message signing on the device's channel: the key and the timestamp are settings
// (SETUP_SIGNING sets them, over a wire only); with signing on, every outgoing frame is signed and
// every incoming one must carry a valid signature — only a ground station's HEARTBEAT may arrive
// unsigned. The frames refused (unsigned, forged, replayed, stale) are counted.
#pragma once

#include <cstdint>

#include "protocol/mavlink.hpp"

namespace strapdown {

enum class SigningSetup : uint8_t { Refused, On, Off };

class MessageSigning {
public:
    MessageSigning() = default;
    MessageSigning(const MessageSigning&) = delete;  // the channel's status points into it
    MessageSigning& operator=(const MessageSigning&) = delete;

    // The settings are the three a device keeps (DeviceSettings' signingEnabled, signingKey,
    // signingTimestamp: firmware/app/signing/mavlink/), passed one by one: this file compiles in
    // every build, those without signing too, whose DeviceSettings has none of them.
    using Key = uint8_t[32];

    // Signing on `channel` on or off as the settings say; `nowUs` (device clock) anchors the
    // timestamp the settings hold.
    void apply(bool enabled, const Key& key, uint64_t keptTimestamp, uint8_t channel, uint64_t nowUs);
    // With signing on: moves the signing timestamp (10 µs units) with the device clock; it never
    // goes back.
    void advance(uint64_t keptTimestamp, uint64_t nowUs);
    // SETUP_SIGNING into the settings (a key of zeros turns signing off): refused unless it came
    // over a wire, where the key cannot be overheard. The caller saves and applies.
    static SigningSetup setup(const mavlink_setup_signing_t& request, bool wired, uint8_t& enabled, Key& key,
                              uint64_t& keptTimestamp);

    uint64_t timestamp() const { return state_.signing.timestamp; }  // what `save` keeps
    uint32_t refusedFrames() const { return state_.refusedFrames; }

private:
    // MAVLink's signing state for the channel, typed. The parser's callback gets the channel's
    // status, whose `signing` points at `signing`, the first member: so the callback finds the
    // counter beside it without a global.
    struct State {
        mavlink_signing_t signing;
        mavlink_signing_streams_t streams;
        uint32_t refusedFrames;
    };
    static bool acceptUnsigned(const mavlink_status_t* status, uint32_t messageId);

    State state_{};
    uint64_t baseUs_ = 0;  // device time when the signing timestamp was last set
};

}  // namespace strapdown
