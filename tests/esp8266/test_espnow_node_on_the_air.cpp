// ESP-NOW between an ESP8266 node and the ESP32 gateway on the test air: the ESP8266's real glue
// (platform/esp8266/espnow_radio.cpp, compiled against the SDK's real declarations) over the SDK's
// functions implemented with the SDK's rules (espnow_sdk_on_air.hpp), the same portable node logic
// as the ESP32's (comms/espnow_node_link), and the gateway as the ESP32 runs it.
#include <doctest/doctest.h>

#include <vector>

#include "app/device_application.hpp"
#include "comms/espnow_gateway.hpp"
#include "comms/espnow_node_link.hpp"
#include "espnow_sdk_on_air.hpp"
#include "fake_platform.hpp"
#include "platform/esp8266/espnow_radio.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {
constexpr uint8_t kHostChannel = 2;

struct Counts {
    size_t heartbeats = 0, attitudes = 0, parameterValues = 0;
};

void count(std::vector<uint8_t>& bytes, Counts& counts) {
    mavlink_message_t m;
    mavlink_status_t s;
    for (uint8_t b : bytes) {
        if (mavlink_parse_char(kHostChannel, b, &m, &s) != MAVLINK_FRAMING_OK) continue;
        counts.heartbeats += m.msgid == MAVLINK_MSG_ID_HEARTBEAT && m.sysid == 1;
        counts.attitudes += m.msgid == MAVLINK_MSG_ID_ATTITUDE_QUATERNION;
        counts.parameterValues += m.msgid == MAVLINK_MSG_ID_PARAM_VALUE;
    }
    bytes.clear();
}

void hostSends(QueueLink& serial, const mavlink_message_t& m) {
    uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
    const uint16_t n = mavlink_msg_to_send_buffer(buffer, &m);
    serial.incoming.insert(serial.incoming.end(), buffer, buffer + n);
}

// The ESP8266 node with the device application, the ESP32 gateway on channel 11, and the loop of
// both boards for `seconds` of device time.
struct Boards {
    explicit Boards(const uint8_t* key = nullptr) : gatewayRadio(air, 0x01, 11, key), chip(air, 0x0A, 1, key) {}
    FakeAir air;
    FakeClock clock;
    FakeRadio gatewayRadio;
    Esp8266Chip chip;
    Esp8266EspNowRadio radio;
    QueueLink serial;
    EspNowGateway gateway{serial, gatewayRadio};
    StillImu imu{clock};
    Counts counts;

    void run(EspNowNodeLink& link, DeviceApplication& app, uint64_t untilUs, bool askParameters) {
        mavlink_message_t heartbeat, request;
        mavlink_msg_heartbeat_pack_chan(255, 190, kHostChannel, &heartbeat, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, 0, 0, 0);
        mavlink_msg_param_request_list_pack_chan(255, 190, kHostChannel, &request, 1, 1);
        for (; clock.now < untilUs; clock.now += 1000) {
            app.step();
            link.poll();
            for (auto& p : gatewayRadio.inbox)
                gateway.fromNode(p.from, p.data.data(), p.data.size(), -60, clock.now, p.broadcast);
            gatewayRadio.inbox.clear();
            if (clock.now % 500000 == 0) hostSends(serial, heartbeat);
            if (askParameters && clock.now == 8000000) hostSends(serial, request);  // the host asks through the gateway
            gateway.poll(clock.now);
            chip.deliverReceived();  // the SDK's callback, into the glue's queue
            radio.drain([&](const MacAddress& mac, const uint8_t* data, size_t length, int8_t, bool broadcast) {
                link.received(mac, data, length, broadcast);  // broadcast: as the glue inferred it
            });
            count(serial.sent, counts);
        }
    }
};

DeviceConfig stillImuConfig() {
    DeviceConfig config;  // the fake IMU's scales: 4096 LSB/g, 32.8 LSB/(°/s), 0.15 µT/LSB
    config.defaults.accelerometerSensitivity = 9.80665f / 4096.0f;
    config.defaults.gyroscopeSensitivity = 3.14159265f / 180.0f / 32.8f;
    config.defaults.magnetometerSensitivity = 0.15f;
    return config;
}
}  // namespace

TEST_CASE("an ESP8266 node on the wrong channel finds the ESP32 gateway and the application talks both ways") {
    Boards b;
    REQUIRE(b.radio.begin(nullptr));
    EspNowNodeLink link(b.radio, b.clock, 1);
    DeviceApplication app(b.imu, link, b.clock, stillImuConfig(), nullptr);
    // Before the gateway answered: the broadcast peer only, and a stranger is refused by the SDK.
    CHECK(b.chip.peers() == 1);
    const uint8_t packet[4] = {1, 2, 3, 4};
    CHECK_FALSE(b.radio.send(b.gatewayRadio.mac, packet, sizeof packet));
    b.run(link, app, 10000000, true);
    CHECK(link.paired());
    CHECK(link.gateway() == b.gatewayRadio.mac);
    CHECK(b.chip.radio.channel() == 11);  // wifi_set_channel followed the scan to the gateway
    CHECK(b.chip.peers() == 2);           // broadcast and the gateway
    CHECK(b.chip.encryptedPeers() == 0);
    CHECK(b.counts.heartbeats >= 2);
    CHECK(b.counts.attitudes > 800);         // 200 Hz once paired (about 5.5 s in)
    CHECK(b.counts.parameterValues > 60);    // the host's PARAM_REQUEST_LIST reached the node and was answered
    CHECK(b.radio.dropped() == 0);
    // Only unicast to the gateway once paired (the SDK sends to peers only: the gateway is one).
    size_t toGateway = 0;
    for (const auto& p : b.chip.radio.sent) toGateway += p.to == b.gatewayRadio.mac;
    CHECK(toGateway > 500);
}

TEST_CASE("with a key the ESP8266 node pairs encrypted with the ESP32 gateway (broadcasts told apart without rx info), within the SDK's limits") {
    const uint8_t key[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
    Boards b(key);
    REQUIRE(b.radio.begin(key));
    EspNowNodeLink link(b.radio, b.clock, 1);
    DeviceApplication app(b.imu, link, b.clock, stillImuConfig(), nullptr);
    CHECK(b.chip.peers() == 1);
    CHECK(b.chip.encryptedPeers() == 0);  // the SDK refuses an encrypted broadcast peer: the glue adds it plain
    b.run(link, app, 10000000, true);
    CHECK(link.paired());
    CHECK(link.gateway() == b.gatewayRadio.mac);
    CHECK(b.chip.peers() == 2);
    CHECK(b.chip.encryptedPeers() == 1);
    CHECK(link.bytesWithheld() > 0);  // nothing of the stream left in plaintext before pairing
    for (const auto& p : b.chip.radio.sent) CHECK((!p.broadcast || p.data.size() < 30));  // broadcasts: hellos only
    CHECK(b.counts.attitudes > 800);
    CHECK(b.counts.parameterValues > 60);
    // The SDK's limit of six encrypted peers: the glue's seventh is refused with its reason.
    for (uint8_t i = 0; i < 5; ++i) CHECK(b.radio.addPeer(MacAddress{{0x24, 0x0A, 0xC4, 0x00, 0x10, i}}) == PeerAdd::Added);
    CHECK(b.chip.encryptedPeers() == 6);
    CHECK(b.radio.addPeer(MacAddress{{0x24, 0x0A, 0xC4, 0x00, 0x10, 0x77}}) == PeerAdd::EncryptedFull);
    CHECK(b.radio.removePeer(MacAddress{{0x24, 0x0A, 0xC4, 0x00, 0x10, 0}}));
    CHECK_FALSE(b.radio.removePeer(MacAddress{{0x24, 0x0A, 0xC4, 0x00, 0x10, 0}}));
}
