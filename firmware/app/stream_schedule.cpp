#include "app/stream_schedule.hpp"

#include <cstdint>

#include "read_only_data.hpp"  // this build's: firmware/app/read_only/<ram|flash>/, on the include path

namespace strapdown {

// The next times due are not set: each is written when its stream's `scheduled_` bit is set (in
// due()), before it is read, and every bit starts clear.
StreamSchedule::StreamSchedule() {
    for (Stream& stream : streams_) stream.intervalUs = int32_t(kOff);
}

int32_t StreamSchedule::clampInterval(int64_t intervalUs) {
    constexpr int64_t kLongest = 0x7FFFFFFF;  // µs: 35 minutes
    if (intervalUs < 0) return int32_t(kOff);
    return int32_t(intervalUs > kLongest ? kLongest : intervalUs);
}

// Out of line: the settings' loop and the commands take it, and inlined each was a copy of its two
// float comparisons and its conversion (libgcc calls on the AVR).
[[gnu::noinline]] int32_t StreamSchedule::intervalOf(float intervalUs) {
    if (intervalUs < 0.0f) return int32_t(kOff);
    // 2^31 and above: the longest interval (every float below 2^31 converts exactly as it did in 64 bits).
    return intervalUs >= 2147483648.0f ? int32_t(0x7FFFFFFF) : int32_t(intervalUs);
}

void StreamSchedule::apply(const DeviceSettings& settings, int stream) {
    for (size_t i = 0; i < kStreamCount; ++i) {
        if (stream != kAll && stream != int(i)) continue;
        const int32_t interval = intervalOf(settings.streamIntervalUs[i]);
        if (interval != streams_[i].intervalUs) {
            streams_[i].intervalUs = interval;
            scheduled_ &= uint8_t(~bit(int(i)));
        }
    }
}

// The message ids alone, in StreamId order, kept with the constant data (flash on the AVR), not
// kStreams (with its parameter names it would be a copy in the program's data, which on the AVR
// is RAM), and searched by a loop: a switch of the table's lines was 124 bytes of comparisons on
// the AVR, this table 16 and its loop a few instructions.
// Low byte first; read a byte at a time (on the AVR an LPM each, no copy through the stack).
#define STRAPDOWN_STREAM_MESSAGE(id, message, parameter, interval) {uint8_t(message & 0xFF), uint8_t(message >> 8)},
constexpr uint8_t kStreamMessages[kStreamCount][2] SD_READ_ONLY = {STRAPDOWN_STREAMS(STRAPDOWN_STREAM_MESSAGE)};
#undef STRAPDOWN_STREAM_MESSAGE

int StreamSchedule::find(uint32_t messageId) {
    // A stream the build does not publish is no stream: asked for, it is refused.
    if (!published(messageId)) return -1;
    // Every stream's message id is below 2^16 (static_assert below): 16-bit comparisons.
    if (messageId > 0xFFFFu) return -1;
    const uint8_t* message = kStreamMessages[0];
    for (uint8_t stream = 0; stream < kStreamCount; ++stream, message += 2)
        if (uint16_t(readOnlyByte(message) | readOnlyByte(message + 1) << 8) == uint16_t(messageId)) return int(stream);
    return -1;
}

constexpr bool streamIdsBelow65536() {
    for (const StreamInfo& stream : kStreams)
        if (stream.messageId > 0xFFFFu) return false;
    return true;
}
static_assert(streamIdsBelow65536(), "StreamSchedule::find compares 16-bit message ids");

bool StreamSchedule::setInterval(uint32_t messageId, int64_t intervalUs) {
    const int i = find(messageId);
    if (i < 0) return false;
    setInterval(StreamId(i), clampInterval(intervalUs));
    return true;
}

void StreamSchedule::setInterval(StreamId stream, int32_t intervalUs) {
    streams_[stream].intervalUs = intervalUs;
    scheduled_ &= uint8_t(~bit(stream));
}

bool StreamSchedule::due(StreamId id, uint32_t now, bool sampleStep) {
    Stream& stream = streams_[id];
    const uint8_t mask = bit(id);
    if (requested_ & mask) {  // MAV_CMD_REQUEST_MESSAGE: once, now
        requested_ &= uint8_t(~mask);
        return true;
    }
    if (stream.intervalUs < 0) return false;
    if (stream.intervalUs == kEveryStep) return sampleStep;
    const uint32_t interval = uint32_t(stream.intervalUs);
    if (!(scheduled_ & mask)) {  // due at once, then on the phase of the clock's zero
        scheduled_ |= mask;
        stream.nextDueUs = interval <= now ? now + interval : interval;
        return true;
    }
    if (int32_t(now - stream.nextDueUs) < 0) return false;
    // Keep the phase, but never try to catch up a backlog (after a stall, one frame, not many).
    stream.nextDueUs += interval;
    if (int32_t(stream.nextDueUs - now) <= 0) stream.nextDueUs = now + interval;
    return true;
}

}  // namespace strapdown
