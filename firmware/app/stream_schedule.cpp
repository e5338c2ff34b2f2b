#include "app/stream_schedule.hpp"

namespace strapdown {

void StreamSchedule::apply(const DeviceSettings& settings, int stream) {
    for (size_t i = 0; i < kStreamCount; ++i) {
        if (stream != kAll && stream != int(i)) continue;
        const int64_t interval = settings.streamIntervalUs[i] < 0.0f ? kOff : int64_t(settings.streamIntervalUs[i]);
        if (interval != streams_[i].intervalUs) {
            streams_[i].intervalUs = interval;
            streams_[i].nextDueUs = 0;
        }
    }
}

// A switch of the table's lines, not a search of kStreams: the table (with its parameter names)
// then needs no copy in the program's data, which on the AVR is RAM.
int StreamSchedule::find(uint32_t messageId) {
#define STRAPDOWN_STREAM_CASE(id, message, parameter, interval) \
    case message: return int(id);
    switch (messageId) {
        STRAPDOWN_STREAMS(STRAPDOWN_STREAM_CASE)
        default: return -1;
    }
#undef STRAPDOWN_STREAM_CASE
}

bool StreamSchedule::setInterval(uint32_t messageId, int64_t intervalUs) {
    const int i = find(messageId);
    if (i < 0) return false;
    streams_[i].intervalUs = intervalUs < 0 ? kOff : intervalUs;
    streams_[i].nextDueUs = 0;
    return true;
}

bool StreamSchedule::due(StreamId id, uint64_t nowUs, bool sampleStep) {
    Stream& stream = streams_[id];
    if (stream.requested) {  // MAV_CMD_REQUEST_MESSAGE: once, now
        stream.requested = false;
        return true;
    }
    if (stream.intervalUs < 0) return false;
    if (stream.intervalUs == kEveryStep) return sampleStep;
    if (nowUs < stream.nextDueUs) return false;
    // Keep the phase, but never try to catch up a backlog (after a stall, one frame, not many).
    stream.nextDueUs += uint64_t(stream.intervalUs);
    if (stream.nextDueUs <= nowUs) stream.nextDueUs = nowUs + uint64_t(stream.intervalUs);
    return true;
}

}  // namespace strapdown
