#include <doctest/doctest.h>

#include <algorithm>
#include <vector>

#include "app/device_application.hpp"
#include "comms/merged_link.hpp"
#include "fake_platform.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {
std::vector<uint8_t> timeFrame(uint8_t system, uint32_t bootMs) {
    mavlink_message_t m;
    mavlink_msg_system_time_pack_chan(system, 1, MAVLINK_COMM_3, &m, 0, bootMs);
    std::vector<uint8_t> out(MAVLINK_MAX_PACKET_LEN);
    out.resize(mavlink_msg_to_send_buffer(out.data(), &m));
    return out;
}
}  // namespace

TEST_CASE("reads are whole frames of one source, and say which; writes go to both") {
    QueueLink wire, radio;
    MergedLink merged(wire, radio);
    auto a = timeFrame(1, 111), b = timeFrame(2, 222), c = timeFrame(3, 333);
    // Half of a wired frame, a whole radio frame, then the rest of the wired one and another.
    wire.incoming.insert(wire.incoming.end(), a.begin(), a.begin() + 5);
    radio.incoming.insert(radio.incoming.end(), b.begin(), b.end());
    uint8_t buffer[300];
    size_t n = merged.read(buffer, sizeof buffer);
    CHECK(n == b.size());
    CHECK(std::vector<uint8_t>(buffer, buffer + n) == b);
    CHECK_FALSE(merged.lastReadWasWired());
    wire.incoming.insert(wire.incoming.end(), a.begin() + 5, a.end());
    wire.incoming.insert(wire.incoming.end(), c.begin(), c.end());
    n = merged.read(buffer, sizeof buffer);
    std::vector<uint8_t> ac(a);
    ac.insert(ac.end(), c.begin(), c.end());
    CHECK(std::vector<uint8_t>(buffer, buffer + n) == ac);  // both whole, both wired
    CHECK(merged.lastReadWasWired());
    radio.incoming.insert(radio.incoming.end(), c.begin(), c.end());
    n = merged.read(buffer, 4);  // a small reader gets the frame in pieces, still one source
    CHECK(n == 4);
    CHECK_FALSE(merged.lastReadWasWired());
    wire.incoming.insert(wire.incoming.end(), a.begin(), a.end());  // arrives meanwhile: waits its turn
    size_t rest = merged.read(buffer + 4, sizeof buffer - 4);
    CHECK(std::vector<uint8_t>(buffer, buffer + 4 + rest) == c);
    n = merged.read(buffer, sizeof buffer);
    CHECK(std::vector<uint8_t>(buffer, buffer + n) == a);
    CHECK(merged.lastReadWasWired());
    CHECK(merged.read(buffer, sizeof buffer) == 0);

    const uint8_t frame[3] = {1, 2, 3};
    CHECK(merged.write(frame, 3) == 3);
    CHECK(wire.sent.size() == 3);
    CHECK(radio.sent.size() == 3);
}

TEST_CASE("SYS_STATUS reports the bytes a full USB serial refused and the packets the radio lost after taking them") {
    struct Wire : QueueLink {
        bool full = false;  // the host stopped reading: the transmit ring is full
        size_t write(const uint8_t* data, size_t length) override { return full ? 0 : QueueLink::write(data, length); }
    } wire;
    struct Radio : QueueLink {
        uint32_t lost = 0;  // as the BLE link counts its failed notifications
        uint32_t packetsLost() const override { return lost; }
    } radio;
    MergedLink merged(wire, radio);
    FakeClock clock;
    StillImu imu(clock);
    DeviceConfig config;
    config.defaults.accelerometerSensitivity = 9.80665f / 4096.0f;
    config.defaults.gyroscopeSensitivity = 3.14159265f / 180.0f / 32.8f;
    config.defaults.magnetometerSensitivity = 0.15f;
    DeviceApplication app(imu, merged, clock, config, nullptr);
    const auto runUntil = [&](uint64_t until) {
        for (; clock.now < until; clock.now += 1000) app.step();
    };
    runUntil(500000);
    wire.full = true;  // half a second with the cable's reader gone
    runUntil(1000000);
    wire.full = false;
    radio.lost = 7;
    wire.sent.clear();
    runUntil(2100000);  // the next SYS_STATUS (1 Hz)
    mavlink_message_t m;
    mavlink_status_t s;
    bool seen = false;
    for (uint8_t b : wire.sent) {
        if (mavlink_parse_char(MAVLINK_COMM_2, b, &m, &s) != MAVLINK_FRAMING_OK || m.msgid != MAVLINK_MSG_ID_SYS_STATUS) continue;
        seen = true;
        CHECK(mavlink_msg_sys_status_get_errors_count1(&m) == std::min<uint32_t>(app.bytesDropped(), 65535));
        CHECK(mavlink_msg_sys_status_get_errors_count1(&m) > 1000);  // half a second of the stream
        CHECK(mavlink_msg_sys_status_get_errors_count2(&m) == 7);
    }
    CHECK(seen);
}
