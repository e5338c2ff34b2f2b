#include <doctest/doctest.h>

#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "app/device_application.hpp"
#include "comms/espnow_gateway.hpp"
#include "comms/espnow_node_link.hpp"
#include "fake_air.hpp"
#include "fake_platform.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {
constexpr uint8_t kHostChannel = 2;

std::vector<uint8_t> frame(uint8_t system, uint8_t sequence, uint32_t bootMs) {
    mavlink_message_t m;
    mavlink_get_channel_status(MAVLINK_COMM_3)->current_tx_seq = sequence;  // the sequence number it will carry
    mavlink_msg_system_time_pack_chan(system, 1, MAVLINK_COMM_3, &m, 0, bootMs);
    std::vector<uint8_t> out(MAVLINK_MAX_PACKET_LEN);
    out.resize(mavlink_msg_to_send_buffer(out.data(), &m));
    return out;
}

std::vector<mavlink_message_t> parse(std::vector<uint8_t>& bytes) {
    std::vector<mavlink_message_t> out;
    mavlink_message_t m;
    mavlink_status_t s;
    for (uint8_t b : bytes)
        if (mavlink_parse_char(kHostChannel, b, &m, &s) == MAVLINK_FRAMING_OK) out.push_back(m);
    bytes.clear();
    return out;
}

void hostSends(QueueLink& serial, const mavlink_message_t& m) {
    uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
    const uint16_t n = mavlink_msg_to_send_buffer(buffer, &m);
    serial.incoming.insert(serial.incoming.end(), buffer, buffer + n);
}

void deliverTo(EspNowGateway& gateway, FakeRadio& radio, uint64_t now) {
    for (auto& p : radio.inbox) gateway.fromNode(p.from, p.data.data(), p.data.size(), -60, now, p.broadcast);
    radio.inbox.clear();
}

void deliverTo(EspNowNodeLink& link, FakeRadio& radio) {
    for (auto& p : radio.inbox) link.received(p.from, p.data.data(), p.data.size(), p.broadcast);
    radio.inbox.clear();
}
}  // namespace

TEST_CASE("two nodes' packets, interleaved mid-frame, reach the serial port as whole frames of each") {
    FakeAir air;
    FakeRadio gatewayRadio(air, 0x01, 6), a(air, 0x0A, 6), b(air, 0x0B, 6);
    QueueLink serial;
    EspNowGateway gateway(serial, gatewayRadio);
    std::vector<uint8_t> streamA, streamB;
    for (int i = 0; i < 20; ++i) {
        auto fa = frame(1, uint8_t(i), uint32_t(i)), fb = frame(2, uint8_t(i), uint32_t(100 + i));
        streamA.insert(streamA.end(), fa.begin(), fa.end());
        streamB.insert(streamB.end(), fb.begin(), fb.end());
    }
    // Packets of 7 bytes alternately from each node: every frame is split across packets.
    for (size_t at = 0; at < std::max(streamA.size(), streamB.size()); at += 7) {
        if (at < streamA.size()) gateway.fromNode(a.mac, streamA.data() + at, std::min<size_t>(7, streamA.size() - at), -50, 1000);
        if (at < streamB.size()) gateway.fromNode(b.mac, streamB.data() + at, std::min<size_t>(7, streamB.size() - at), -70, 1000);
    }
    gateway.poll(1000);  // also publishes its HEARTBEAT and the per-node statistics
    std::vector<uint32_t> fromA, fromB;
    size_t nodeReports = 0;
    for (const auto& m : parse(serial.sent)) {
        if (m.msgid == MAVLINK_MSG_ID_SYSTEM_TIME) {
            (m.sysid == 1 ? fromA : fromB).push_back(mavlink_msg_system_time_get_time_boot_ms(&m));
        } else if (m.msgid == MAVLINK_MSG_ID_STRAPDOWN_GATEWAY_NODE) {
            mavlink_strapdown_gateway_node_t node;
            mavlink_msg_strapdown_gateway_node_decode(&m, &node);
            CHECK(uint32_t(node.frames_in) == 20);
            CHECK(uint32_t(node.frames_lost) == 0);
            CHECK(node.channel == 6);
            CHECK(node.rssi == (node.node_system_id == 1 ? -50 : -70));
            ++nodeReports;
        }
    }
    CHECK(nodeReports == 2);
    REQUIRE(fromA.size() == 20);
    REQUIRE(fromB.size() == 20);
    for (uint32_t i = 0; i < 20; ++i) {
        CHECK(fromA[i] == i);
        CHECK(fromB[i] == 100 + i);
    }
    CHECK(gateway.peers().size() == 2);
    CHECK(gatewayRadio.peers.size() == 2);  // each new node registered with the radio
}

TEST_CASE("the host's commands go to the node they target; broadcasts to every node; losses counted") {
    FakeAir air;
    FakeRadio gatewayRadio(air, 0x01, 6), a(air, 0x0A, 6), b(air, 0x0B, 6);
    QueueLink serial;
    EspNowGateway gateway(serial, gatewayRadio);
    auto f1 = frame(1, 0, 0), f2 = frame(2, 0, 0), f2later = frame(2, 5, 0);  // four of node 2's frames lost
    gateway.fromNode(a.mac, f1.data(), f1.size(), -50, 0);
    gateway.fromNode(b.mac, f2.data(), f2.size(), -50, 0);
    gateway.fromNode(b.mac, f2later.data(), f2later.size(), -50, 0);
    CHECK(gateway.peers().at(1).framesLost == 4);
    CHECK(a.inbox.size() == 1);  // each new node was greeted with the gateway's HEARTBEAT
    gateway.poll(0);             // the first statistics, with every node's HEARTBEAT
    a.inbox.clear();
    b.inbox.clear();

    mavlink_message_t command;
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &command, 2, 1, MAV_CMD_PREFLIGHT_STORAGE, 0, 1, 0, 0, 0,
                                       0, 0, 0);
    hostSends(serial, command);
    mavlink_message_t heartbeat;
    mavlink_msg_heartbeat_pack_chan(255, 190, kHostChannel, &heartbeat, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, 0, 0, 0);
    hostSends(serial, heartbeat);
    gateway.poll(10);
    CHECK(a.inbox.size() == 1);  // only the heartbeat
    CHECK(b.inbox.size() == 2);  // the command, then the heartbeat
    CHECK(gateway.framesFromHost() == 2);

    // A frame longer than an ESP-NOW packet (a signed PARAM_EXT_SET: 10 + 255 + 2 + 13 = 280 bytes at most)
    // is sent in two packets and joined by the node.
    mavlink_message_t big;
    char value[128] = {};
    for (int i = 0; i < 127; ++i) value[i] = 'x';
    char name[17] = "LNK_WIFI_SSID";  // MAVLink copies 16 characters
    mavlink_msg_param_ext_set_pack_chan(255, 190, kHostChannel, &big, 2, 1, name, value, MAV_PARAM_EXT_TYPE_CUSTOM);
    hostSends(serial, big);
    b.inbox.clear();
    gateway.poll(20);
    REQUIRE(b.inbox.size() == (big.len + 12 > 250 ? 2u : 1u));
}

TEST_CASE("the peer table keeps 19 nodes (20 ESP-NOW peers with the broadcast one); the one silent longest makes room") {
    EspNowPeerTable table;
    for (uint8_t i = 0; i < 19; ++i) table.touch({{2, 0, 0, 0, 0, i}}, 1000 + i);
    CHECK(table.size() == 19);
    table.touch({{2, 0, 0, 0, 0, 0}}, 5000);  // node 0 speaks again
    bool added = false, didEvict = false;
    MacAddress evicted{};
    CHECK(table.nextEviction()->mac == MacAddress{{2, 0, 0, 0, 0, 1}});
    table.touch({{2, 0, 0, 0, 0, 99}}, 6000, &added, &evicted, &didEvict);
    CHECK(added);
    CHECK(didEvict);
    CHECK(evicted == MacAddress{{2, 0, 0, 0, 0, 1}});
    CHECK(table.size() == 19);
    CHECK(table.find({{2, 0, 0, 0, 0, 1}}) == nullptr);  // node 1 was the stalest
    CHECK(table.find({{2, 0, 0, 0, 0, 0}}) != nullptr);
}

TEST_CASE("a board on the wrong channel finds its gateway, and the device application talks through it") {
    FakeAir air;
    FakeClock clock;
    FakeRadio gatewayRadio(air, 0x01, 11), nodeRadio(air, 0x0A, 1);
    QueueLink serial;
    EspNowGateway gateway(serial, gatewayRadio);
    EspNowNodeLink link(nodeRadio, clock, 1);
    StillImu imu(clock);
    DeviceConfig config;  // the fake IMU's scales: 4096 LSB/g, 32.8 LSB/(°/s), 0.15 µT/LSB
    config.defaults.accelerometerSensitivity = 9.80665f / 4096.0f;
    config.defaults.gyroscopeSensitivity = 3.14159265f / 180.0f / 32.8f;
    config.defaults.magnetometerSensitivity = 0.15f;
    DeviceApplication app(imu, link, clock, config, nullptr);
    mavlink_message_t hostHeartbeat;
    mavlink_msg_heartbeat_pack_chan(255, 190, kHostChannel, &hostHeartbeat, MAV_TYPE_GCS, MAV_AUTOPILOT_INVALID, 0, 0, 0);
    size_t heartbeats = 0, attitudes = 0;
    for (clock.now = 0; clock.now < 10000000; clock.now += 1000) {
        app.step();
        link.poll();
        deliverTo(gateway, gatewayRadio, clock.now);
        if (clock.now % 500000 == 0) hostSends(serial, hostHeartbeat);  // a ground station's heartbeat, 2 Hz
        gateway.poll(clock.now);
        deliverTo(link, nodeRadio);
        for (const auto& m : parse(serial.sent)) {
            heartbeats += m.msgid == MAVLINK_MSG_ID_HEARTBEAT && m.sysid == 1;
            attitudes += m.msgid == MAVLINK_MSG_ID_ATTITUDE_QUATERNION;
        }
    }
    CHECK(nodeRadio.channel() == 11);
    CHECK(link.paired());
    CHECK(link.gateway() == gatewayRadio.mac);
    CHECK(link.channelScan().hops() >= 9);  // 1 → 11
    CHECK(heartbeats >= 2);
    CHECK(attitudes > 800);  // 200 Hz once paired (about 5.5 s in: 3 s of silence, then 10 hops of 0.25 s)
    size_t bytes = 0;
    for (const auto& p : nodeRadio.sent) bytes += p.data.size();
    MESSAGE("packets ", nodeRadio.sent.size(), " bytes ", bytes);
    // Batched: each estimator step's frames (about 170 bytes) leave in one packet, not one per frame.
    CHECK(nodeRadio.sent.size() < 10 * 210 + 100);
}

TEST_CASE("the gateway takes its ESP-NOW key over the serial port, never sends it back, and refuses a bad one") {
    struct Keys : GatewayKeyStore {
        uint8_t key[16] = {};
        bool set = false;
        bool store(const uint8_t* k, bool s) override {
            std::memcpy(key, k, 16);
            set = s;
            return true;
        }
        bool keySet() const override { return set; }
    } keys;
    FakeAir air;
    FakeRadio radio(air, 0x01, 1);
    QueueLink serial;
    EspNowGateway gateway(serial, radio, 245, &keys);
    auto setKey = [&](const char* text) {
        char name[17] = "LNK_ESPNOW_KEY";
        char value[128] = {};
        std::memcpy(value, text, strnlen(text, 128));
        mavlink_message_t m;
        mavlink_msg_param_ext_set_pack_chan(255, 190, kHostChannel, &m, 245, 0, name, value, MAV_PARAM_EXT_TYPE_CUSTOM);
        hostSends(serial, m);
        gateway.poll(0);
        for (const auto& r : parse(serial.sent)) {
            if (r.msgid != MAVLINK_MSG_ID_PARAM_EXT_ACK) continue;
            mavlink_param_ext_ack_t ack;
            mavlink_msg_param_ext_ack_decode(&r, &ack);
            return std::make_pair(int(ack.param_result), std::string(ack.param_value, strnlen(ack.param_value, 128)));
        }
        return std::make_pair(-1, std::string());
    };
    auto r = setKey("00112233445566778899AABBCCDDEEFF");
    CHECK(r.first == PARAM_ACK_ACCEPTED);
    CHECK(r.second == "set");
    CHECK(keys.set);
    CHECK(keys.key[15] == 0xFF);
    r = setKey("not a key");
    CHECK(r.first == PARAM_ACK_FAILED);
    CHECK(keys.key[15] == 0xFF);  // kept
    CHECK(radio.sent.empty());  // none of this went to the nodes
}
