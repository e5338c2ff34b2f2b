// The small receiver of the builds without signing (firmware/app/signing/none/frame_receiver.hpp,
// the ATmega328P's), run natively: its own executable, since the application's tests are built
// with the other receiver (signing/mavlink) and the two share a name.
#include <doctest/doctest.h>

#include <cstring>
#include <vector>

#include "app/signing/none/frame_receiver.hpp"
#include "protocol/telemetry_frames.hpp"

using namespace strapdown;

namespace {

std::vector<uint8_t> frameOf(uint32_t id, uint8_t crcExtra, const void* payload, size_t length) {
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
