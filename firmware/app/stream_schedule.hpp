// When each stream the application publishes is due: an interval per stream, 0 = every estimator
// step, negative = off; the phase is kept, a backlog is never caught up. The SR_* settings are the
// intervals a boot starts with; MAV_CMD_SET_MESSAGE_INTERVAL changes one until the next boot (as in
// MAVLink's message-interval protocol), so a host asking for a stream never changes what is saved.
#pragma once

#include <cstdint>

#include "app/device_settings.hpp"
#include "device_extras.hpp"  // this build's: firmware/app/extras/<full|minimal>/, on the include path

namespace strapdown {

class StreamSchedule {
public:
    // Every stream off until apply(): written by a loop, since the members' initialisers made
    // avr-gcc copy the whole array from an 80-byte image in .data, which on the AVR is RAM.
    StreamSchedule();
    static constexpr int64_t kEveryStep = 0;
    static constexpr int64_t kOff = -1;
    static constexpr int kAll = kStreamCount;
    static_assert(kStreamCount <= 8, "a bit per stream in a byte");

    // The intervals of the settings, of `stream` only or of all (a changed one restarts its phase).
    void apply(const DeviceSettings& settings, int stream = kAll);
    // What MAV_CMD_SET_MESSAGE_INTERVAL does: false for a message id that is not a stream.
    bool setInterval(uint32_t messageId, int64_t intervalUs);
    // The same for a stream already found, with an interval already in range (intervalOf's, or
    // kEveryStep): no second search, no 64-bit clamping.
    void setInterval(StreamId stream, int32_t intervalUs);
    // The stream that sends `messageId`, or −1.
    static int find(uint32_t messageId);
    // Whether this build publishes the stream of `messageId` (device_extras.hpp: SCALED_IMU is left
    // out of the ATmega328P's): one it does not is no stream (find() refuses it) and has no SR_*
    // parameter (parameter_table.cpp).
    static constexpr bool published(uint32_t messageId) {
        return DeviceExtras::kScaledImu || messageId != MAVLINK_MSG_ID_SCALED_IMU;
    }
    int64_t interval(StreamId stream) const { return int64_t(streams_[stream].intervalUs); }
    // MAV_CMD_REQUEST_MESSAGE: `stream` is due once at the next pass, whatever its interval.
    void request(StreamId stream) { requested_ |= bit(stream); }
    // Whether `stream` is to be sent now (`sampleStep`: this pass processed a sample). `nowUs`: the
    // low 32 bits of the device clock, which wrap every 71.6 minutes; times are compared by their
    // difference, so the wrap is harmless (an interval is at most 35 minutes).
    bool due(StreamId stream, uint32_t nowUs, bool sampleStep);
    // An interval in µs as SR_* and MAV_CMD_SET_MESSAGE_INTERVAL's float gives it: −1 (off) for a
    // negative one, at most 35 minutes. In 32 bits: a float to int64 conversion is 120 bytes of
    // libgcc on the AVR, and the int64 arithmetic around it more.
    static int32_t intervalOf(float intervalUs);

private:
    // 32-bit: an interval is at most SR_*'s 10 s (a requested one is clamped to 35 min), and
    // the next time due is compared as the difference of the clock's low 32 bits, which wraps
    // every 71 minutes, harmlessly. Half the RAM of 64-bit fields, and far less code on an AVR.
    struct Stream {
        int32_t intervalUs;
        uint32_t nextDueUs;
    };
    static int32_t clampInterval(int64_t intervalUs);
    static uint8_t bit(int stream) { return uint8_t(1u << stream); }
    Stream streams_[kStreamCount];
    // One bit per stream (StreamId), not a bool each: 14 bytes of the ATmega328P's RAM.
    uint8_t scheduled_ = 0;  // the stream's nextDueUs holds a time (a new interval is due at once)
    uint8_t requested_ = 0;  // MAV_CMD_REQUEST_MESSAGE asked for it
};

}  // namespace strapdown
