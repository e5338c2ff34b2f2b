// The small receiver of the builds without signing (firmware/app/signing/none/frame_receiver.hpp,
// the ATmega328P's), run natively: its own executable, since the application's tests are built
// with the other receiver (signing/mavlink) and the two share a name.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "app/signing/none/frame_receiver.hpp"
#include "protocol/telemetry_frames.hpp"

using namespace strapdown;

namespace {

// Sequence number 0 on every frame: packFrame takes the channel's next one, a global counter, and a
// test case's bytes (where a cut frame's CRC fails, where the parser finds its next start byte) must
// not depend on which test cases ran before it (ctest runs each alone).
std::vector<uint8_t> frameOf(uint32_t id, uint8_t crcExtra, const void* payload, size_t length) {
    mavlink_get_channel_status(0)->current_tx_seq = 0;
    std::vector<uint8_t> frame(frameLength(length));
    frame.resize(packFrame(frame.data(), frame.size(), 7, 9, 0, id, crcExtra, payload, length));
    return frame;
}

// Feeds `bytes`; the frames completed, each as (message id, sender, payload bytes).
struct Received {
    uint32_t id;
    uint8_t system, component;
    std::vector<uint8_t> payload;
};
std::vector<Received> feed(FrameReceiver& receiver, const std::vector<uint8_t>& bytes) {
    std::vector<Received> out;
    for (uint8_t b : bytes) {
        ReceivedFrame frame;
        if (receiver.parse(b, frame))
            out.push_back({frame.messageId, frame.systemId, frame.componentId,
                           std::vector<uint8_t>(frame.payload, frame.payload + frame.length)});
    }
    return out;
}

}  // namespace

TEST_CASE("the small receiver takes MAVLink 2 frames as packFrame makes them, and decodes them") {
    FrameReceiver receiver(0);
    mavlink_param_set_t set{};
    set.target_system = 1;
    std::memcpy(set.param_id, "SD_RATE_HZ", 10);
    set.param_value = 100.0f;
    set.param_type = MAV_PARAM_TYPE_REAL32;
    std::vector<uint8_t> bytes = {0x00, 0x13, 0x55};  // line noise before the frame
    const std::vector<uint8_t> frame = frameOf(MAVLINK_MSG_ID_PARAM_SET, MAVLINK_MSG_ID_PARAM_SET_CRC, &set, sizeof set);
    bytes.insert(bytes.end(), frame.begin(), frame.end());
    const auto got = feed(receiver, frame);
    REQUIRE(got.size() == 1);
    CHECK(got[0].id == MAVLINK_MSG_ID_PARAM_SET);
    CHECK(got[0].system == 7);
    CHECK(got[0].component == 9);
    const ReceivedFrame view{got[0].id, 7, 9, uint8_t(got[0].payload.size()), got[0].payload.data()};
    mavlink_param_set_t decoded;
    decode(view, decoded);
    CHECK(std::memcmp(&decoded, &set, sizeof set) == 0);
    CHECK(feed(receiver, bytes).size() == 1);  // after noise too
}

TEST_CASE("a corrupted frame, an unknown message and an unknown incompat flag are dropped; the next frame is taken") {
    FrameReceiver receiver(0);
    mavlink_heartbeat_t beat{};
    beat.type = 1;
    beat.mavlink_version = 3;
    std::vector<uint8_t> bad = frameOf(MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, &beat, sizeof beat);
    bad[12] ^= 0x40;  // a payload bit
    CHECK(feed(receiver, bad).empty());
    std::vector<uint8_t> unknown = frameOf(60000, 0, &beat, sizeof beat);  // no such message
    CHECK(feed(receiver, unknown).empty());
    std::vector<uint8_t> flagged = frameOf(MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, &beat, sizeof beat);
    flagged[2] = 0x02;  // not a flag MAVLink defines
    CHECK(feed(receiver, flagged).empty());
    CHECK(feed(receiver, frameOf(MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, &beat, sizeof beat)).size() == 1);
}

TEST_CASE("a signed frame's signature is skipped and the frame taken") {
    FrameReceiver receiver(0);
    mavlink_timesync_t sync{};
    sync.ts1 = 12345;
    std::vector<uint8_t> frame = frameOf(MAVLINK_MSG_ID_TIMESYNC, MAVLINK_MSG_ID_TIMESYNC_CRC, &sync, sizeof sync);
    // The same frame as a signer would send it: the flag (in the CRC), then 13 bytes of signature.
    frame[2] = MAVLINK_IFLAG_SIGNED;
    uint16_t crc = crc_calculate(frame.data() + 1, uint16_t(frame.size() - 3));
    crc_accumulate(MAVLINK_MSG_ID_TIMESYNC_CRC, &crc);
    frame[frame.size() - 2] = uint8_t(crc);
    frame[frame.size() - 1] = uint8_t(crc >> 8);
    for (int i = 0; i < 13; ++i) frame.push_back(uint8_t(0xA0 + i));
    const auto got = feed(receiver, frame);
    REQUIRE(got.size() == 1);
    CHECK(got[0].id == MAVLINK_MSG_ID_TIMESYNC);
    CHECK(feed(receiver, frameOf(MAVLINK_MSG_ID_TIMESYNC, MAVLINK_MSG_ID_TIMESYNC_CRC, &sync, sizeof sync)).size() == 1);
}

// A MAVLink 1 frame, as MAVLink 1.0 defines it: 0xFE, length, seq, sysid, compid, an 8-bit msgid,
// the payload, then X.25 over the bytes after the STX and the message's CRC extra.
std::vector<uint8_t> version1FrameOf(uint8_t id, uint8_t crcExtra, const void* payload, uint8_t length) {
    std::vector<uint8_t> frame = {MAVLINK_STX_MAVLINK1, length, 42, 7, 9, id};
    const uint8_t* bytes = static_cast<const uint8_t*>(payload);
    for (uint8_t i = 0; i < length; ++i) frame.push_back(bytes[i]);
    uint16_t crc = crc_calculate(frame.data() + 1, uint16_t(frame.size() - 1));
    crc_accumulate(crcExtra, &crc);
    frame.push_back(uint8_t(crc));
    frame.push_back(uint8_t(crc >> 8));
    return frame;
}

TEST_CASE("a MAVLink 1 frame is taken as MAVLink 2's (what pymavlink sends before it has heard MAVLink 2)") {
    FrameReceiver receiver(0);
    mavlink_param_set_t set{};
    set.target_system = 1;
    std::memcpy(set.param_id, "MEKF_ACC_NOISE", 14);
    set.param_value = 1000.0f;
    set.param_type = MAV_PARAM_TYPE_REAL32;
    // After a MAVLink 2 frame whose id has an upper byte (SETUP_SIGNING, 256): the MAVLink 1 id is
    // its 8 bits alone.
    mavlink_setup_signing_t setup{};
    std::vector<uint8_t> bytes = frameOf(MAVLINK_MSG_ID_SETUP_SIGNING, MAVLINK_MSG_ID_SETUP_SIGNING_CRC, &setup, sizeof setup);
    const std::vector<uint8_t> version1 =
        version1FrameOf(MAVLINK_MSG_ID_PARAM_SET, MAVLINK_MSG_ID_PARAM_SET_CRC, &set, MAVLINK_MSG_ID_PARAM_SET_LEN);
    bytes.insert(bytes.end(), version1.begin(), version1.end());
    const auto got = feed(receiver, bytes);
    REQUIRE(got.size() == 2);
    CHECK(got[0].id == MAVLINK_MSG_ID_SETUP_SIGNING);
    CHECK(got[1].id == MAVLINK_MSG_ID_PARAM_SET);
    CHECK(got[1].system == 7);
    CHECK(got[1].component == 9);
    const ReceivedFrame view{got[1].id, 7, 9, uint8_t(got[1].payload.size()), got[1].payload.data()};
    mavlink_param_set_t decoded;
    decode(view, decoded);
    CHECK(std::memcmp(&decoded, &set, sizeof set) == 0);

    std::vector<uint8_t> corrupted = version1;
    corrupted[8] ^= 0x01;  // a payload bit: the CRC no longer matches
    CHECK(feed(receiver, corrupted).empty());
    CHECK(feed(receiver, version1).size() == 1);  // the next one is taken
}

namespace {

// A frame as a sender builds it, of any length, id, flags and version (what packFrame does not make:
// a zero length, a payload longer than the message, a MAVLink 1 frame, a signature).
std::vector<uint8_t> rawFrameOf(bool version2, uint32_t id, uint8_t crcExtra, const std::vector<uint8_t>& payload,
                                uint8_t incompatFlags = 0, uint8_t sequence = 42) {
    std::vector<uint8_t> frame;
    if (version2)
        frame = {MAVLINK_STX, uint8_t(payload.size()), incompatFlags, 0, sequence, 7, 9,
                 uint8_t(id), uint8_t(id >> 8), uint8_t(id >> 16)};
    else
        frame = {MAVLINK_STX_MAVLINK1, uint8_t(payload.size()), sequence, 7, 9, uint8_t(id)};
    frame.insert(frame.end(), payload.begin(), payload.end());
    uint16_t crc = crc_calculate(frame.data() + 1, uint16_t(frame.size() - 1));
    crc_accumulate(crcExtra, &crc);
    frame.push_back(uint8_t(crc));
    frame.push_back(uint8_t(crc >> 8));
    if (version2 && (incompatFlags & MAVLINK_IFLAG_SIGNED) != 0)
        for (int i = 0; i < MAVLINK_SIGNATURE_BLOCK_LEN; ++i) frame.push_back(uint8_t(0xF3 + i));  // 0xFD and 0xFE among them
    return frame;
}

std::vector<uint8_t> joined(std::initializer_list<std::vector<uint8_t>> parts) {
    std::vector<uint8_t> all;
    for (const auto& part : parts) all.insert(all.end(), part.begin(), part.end());
    return all;
}

// MAVLink's own parser (mavlink_frame_char_buffer, without signing: a signature is skipped) over
// `bytes`: the frames it takes, as the small receiver delivers them (the payload's first
// kPayloadCapacity bytes). Frames longer than their message, which the small receiver drops, are
// left out.
std::vector<Received> mavlinkParse(const std::vector<uint8_t>& bytes) {
    mavlink_message_t buffer{}, message{};
    mavlink_status_t status{}, messageStatus{};
    std::vector<Received> out;
    for (uint8_t b : bytes) {
        if (mavlink_frame_char_buffer(&buffer, &status, b, &message, &messageStatus) != MAVLINK_FRAMING_OK) continue;
        const uint8_t* payload = reinterpret_cast<const uint8_t*>(message.payload64);
        const size_t kept = message.len < FrameReceiver::kPayloadCapacity ? message.len : FrameReceiver::kPayloadCapacity;
        out.push_back({message.msgid, message.sysid, message.compid, std::vector<uint8_t>(payload, payload + kept)});
    }
    return out;
}

bool same(const std::vector<Received>& a, const std::vector<Received>& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i].id != b[i].id || a[i].system != b[i].system || a[i].component != b[i].component ||
            a[i].payload != b[i].payload)
            return false;
    return true;
}

}  // namespace

TEST_CASE("a frame of length 0 is taken, with no payload; one longer than its message too, as MAVLink's parser takes it") {
    FrameReceiver receiver(0);
    const auto empty = feed(receiver, rawFrameOf(true, MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, {}));
    REQUIRE(empty.size() == 1);
    CHECK(empty[0].id == MAVLINK_MSG_ID_HEARTBEAT);
    CHECK(empty[0].payload.empty());
    const auto emptyVersion1 = feed(receiver, rawFrameOf(false, MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, {}));
    REQUIRE(emptyVersion1.size() == 1);
    CHECK(emptyVersion1[0].payload.empty());
    // A newer definition's extension fields: the payload's first kPayloadCapacity bytes delivered.
    std::vector<uint8_t> longer(std::min<size_t>(255, FrameReceiver::kPayloadCapacity + 3));
    for (size_t i = 0; i < longer.size(); ++i) longer[i] = uint8_t(i + 1);
    const std::vector<uint8_t> frame = rawFrameOf(true, MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, longer);
    const auto got = feed(receiver, frame);
    REQUIRE(got.size() == 1);
    const size_t kept = std::min<size_t>(longer.size(), FrameReceiver::kPayloadCapacity);
    CHECK(got[0].payload == std::vector<uint8_t>(longer.begin(), longer.begin() + kept));
    CHECK(same(got, mavlinkParse(frame)));
    CHECK(feed(receiver, rawFrameOf(false, MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, longer)).size() == 1);
    const std::vector<uint8_t> full(MAVLINK_MSG_ID_HEARTBEAT_LEN, 0x11);
    CHECK(feed(receiver, rawFrameOf(true, MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, full)).size() == 1);
}

TEST_CASE("a payload without its trailing zeros (MAVLink 2) is delivered as sent and decodes with them zero") {
    FrameReceiver receiver(0);
    mavlink_command_long_t command{};
    command.param1 = 1.0f;
    command.command = MAV_CMD_REQUEST_MESSAGE;
    command.target_system = 1;  // target_component and confirmation zero: not sent
    const std::vector<uint8_t> frame = frameOf(MAVLINK_MSG_ID_COMMAND_LONG, MAVLINK_MSG_ID_COMMAND_LONG_CRC, &command, sizeof command);
    const auto got = feed(receiver, frame);
    REQUIRE(got.size() == 1);
    CHECK(got[0].payload.size() == offsetof(mavlink_command_long_t, target_system) + 1);
    const ReceivedFrame view{got[0].id, 7, 9, uint8_t(got[0].payload.size()), got[0].payload.data()};
    mavlink_command_long_t decoded;
    std::memset(&decoded, 0xA5, sizeof decoded);
    decode(view, decoded);
    CHECK(std::memcmp(&decoded, &command, sizeof command) == 0);
}

TEST_CASE("frames back to back, after garbage, after a truncated frame: as MAVLink's parser takes them") {
    mavlink_heartbeat_t beat{};
    beat.type = 1;
    beat.mavlink_version = 3;
    const std::vector<uint8_t> heartbeat = frameOf(MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_HEARTBEAT_CRC, &beat, sizeof beat);
    mavlink_timesync_t sync{};
    sync.tc1 = 5;
    sync.ts1 = -7;
    const std::vector<uint8_t> timesync = frameOf(MAVLINK_MSG_ID_TIMESYNC, MAVLINK_MSG_ID_TIMESYNC_CRC, &sync, sizeof sync);
    {
        FrameReceiver receiver(0);
        const auto got = feed(receiver, joined({heartbeat, timesync, heartbeat}));
        REQUIRE(got.size() == 3);
        CHECK(got[0].id == MAVLINK_MSG_ID_HEARTBEAT);
        CHECK(got[1].id == MAVLINK_MSG_ID_TIMESYNC);
        CHECK(got[2].id == MAVLINK_MSG_ID_HEARTBEAT);
    }
    {
        FrameReceiver receiver(0);
        // Line noise; a start byte whose incompat flags are unknown, where the parser starts over
        // (MAVLink's); a MAVLink 1 frame of length 0 whose CRC fails.
        const std::vector<uint8_t> noise = {0x00, 0x13, 0x55, 0xFD, 0x02, 0x04};
        const std::vector<uint8_t> badFrame = {0xFE, 0x00, 0x01, 0x02, 0x03, 0x00, 0xAA, 0xBB};
        const auto bytes = joined({noise, heartbeat, badFrame, timesync});
        const auto got = feed(receiver, bytes);
        REQUIRE(got.size() == 2);
        CHECK(got[0].id == MAVLINK_MSG_ID_HEARTBEAT);
        CHECK(got[1].id == MAVLINK_MSG_ID_TIMESYNC);
        CHECK(same(got, mavlinkParse(bytes)));
    }
    {
        // A frame cut short: its payload runs on into the next frame, whose bytes its CRC then
        // fails on; a frame after that is taken. (Where the parser looks for a start byte after
        // the failed CRC, a byte of the swallowed frame equal to one would start a false frame and
        // swallow more, in both parsers: this heartbeat's CRC, 0xF214 with sequence 0, is not.)
        FrameReceiver receiver(0);
        const std::vector<uint8_t> cut(timesync.begin(), timesync.begin() + 14);
        const auto bytes = joined({cut, heartbeat, timesync, heartbeat});
        const auto got = feed(receiver, bytes);
        CHECK(same(got, mavlinkParse(bytes)));
        REQUIRE(!got.empty());
        CHECK(got.back().id == MAVLINK_MSG_ID_HEARTBEAT);
    }
}

TEST_CASE("a signed frame whose CRC fails is dropped after its signature, which is not parsed for a start byte") {
    FrameReceiver receiver(0);
    mavlink_timesync_t sync{};
    sync.ts1 = 99;
    const std::vector<uint8_t> payload(reinterpret_cast<const uint8_t*>(&sync), reinterpret_cast<const uint8_t*>(&sync) + sizeof sync);
    std::vector<uint8_t> bad = rawFrameOf(true, MAVLINK_MSG_ID_TIMESYNC, MAVLINK_MSG_ID_TIMESYNC_CRC, payload, MAVLINK_IFLAG_SIGNED);
    bad[12] ^= 0x01;
    const std::vector<uint8_t> good = rawFrameOf(true, MAVLINK_MSG_ID_TIMESYNC, MAVLINK_MSG_ID_TIMESYNC_CRC, payload);
    const auto bytes = joined({bad, good});
    const auto got = feed(receiver, bytes);
    REQUIRE(got.size() == 1);
    CHECK(got[0].id == MAVLINK_MSG_ID_TIMESYNC);
    CHECK(same(got, mavlinkParse(bytes)));
}

TEST_CASE("over random streams of frames, damaged, cut, flagged, signed and garbage, the frames taken are MAVLink's parser's") {
    uint32_t seed = 12345;
    auto next = [&seed](uint32_t n) {  // a small LCG: the same streams on every run
        seed = seed * 1664525u + 1013904223u;
        return (seed >> 8) % n;
    };
    constexpr mavlink_msg_entry_t kEntries[] = MAVLINK_MESSAGE_CRCS;
    size_t taken = 0;
    for (int stream = 0; stream < 300; ++stream) {
        std::vector<uint8_t> bytes;
        for (int item = 0; item < 12; ++item) {
            const uint32_t kind = next(10);
            if (kind == 0) {  // garbage, start bytes likely
                for (uint32_t n = next(6); n > 0; --n) bytes.push_back(next(3) == 0 ? uint8_t(0xFD + next(2)) : uint8_t(next(256)));
                continue;
            }
            const mavlink_msg_entry_t& entry = kEntries[next(sizeof kEntries / sizeof kEntries[0])];
            const bool version2 = next(4) != 0 || entry.msgid > 255;
            size_t length = version2 ? 1 + next(entry.max_msg_len) : entry.max_msg_len;
            if (next(20) == 0) length = std::min<size_t>(255, entry.max_msg_len + 1 + next(40));  // a newer definition's
            std::vector<uint8_t> payload(length);
            for (uint8_t& b : payload) b = next(4) == 0 ? 0 : uint8_t(next(256));
            uint8_t flags = 0;
            if (version2 && next(5) == 0) flags = MAVLINK_IFLAG_SIGNED;
            if (version2 && next(20) == 0) flags |= uint8_t(1u << (1 + next(7)));  // unknown to MAVLink
            std::vector<uint8_t> frame = rawFrameOf(version2, entry.msgid, entry.crc_extra, payload, flags, uint8_t(next(256)));
            if (next(6) == 0) frame[next(uint32_t(frame.size()))] ^= uint8_t(1u << next(8));  // damaged
            if (next(10) == 0) frame.resize(next(uint32_t(frame.size())));                    // cut short
            bytes.insert(bytes.end(), frame.begin(), frame.end());
        }
        FrameReceiver receiver(0);
        const auto got = feed(receiver, bytes);
        const auto expected = mavlinkParse(bytes);
        taken += got.size();
        INFO("stream " << stream);
        REQUIRE(same(got, expected));
    }
    CHECK(taken > 1000);  // most frames are whole
}
