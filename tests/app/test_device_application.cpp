#include <doctest/doctest.h>

#include "protocol/mavlink.hpp"

#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "allocation_counter.hpp"
#include "app/device_application.hpp"
#include "app/firmware_version.hpp"
#include "app/parameter_table.hpp"
#include "fake_platform.hpp"
#include "host_side.hpp"
#include "platform/posix/simulated_imu.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {

size_t count(const std::vector<mavlink_message_t>& messages, uint32_t id) {
    size_t n = 0;
    for (const auto& m : messages) n += m.msgid == id;
    return n;
}

// MAVLink's pack functions copy 16 characters of a parameter id: give them 16.
struct ParamId {
    char text[17] = {};
    explicit ParamId(const char* name) { std::strncpy(text, name, 16); }
};

void run(DeviceApplication& app, FakeClock& clock, uint64_t untilUs) {
    while (clock.now < untilUs) {
        clock.now += 1000;
        app.step();
    }
}

struct Rig {
    FakeClock clock;
    StillImu imu{clock};
    QueueLink link;
    ArrayStorage storage;
    DeviceApplication app{imu, link, clock, testConfig(), &storage};
};

}  // namespace

TEST_CASE("the application streams its defaults, all of MAVLink's standard set: heartbeat 1 Hz, attitude and IMU every sample") {
    Rig rig;
    run(rig.app, rig.clock, 2000000);  // 2 s at 200 Hz
    const auto messages = received(rig.link);
    CHECK(rig.app.samplesProcessed() == 400);
    CHECK(count(messages, MAVLINK_MSG_ID_HEARTBEAT) == 3);  // at 0, 1 and 2 s
    CHECK(count(messages, MAVLINK_MSG_ID_SYS_STATUS) == 3);
    CHECK(count(messages, MAVLINK_MSG_ID_ATTITUDE_QUATERNION) == 400);  // the first sample initialises
    CHECK(count(messages, MAVLINK_MSG_ID_HIGHRES_IMU) == 400);
    CHECK(count(messages, MAVLINK_MSG_ID_RAW_IMU) == 0);
    CHECK(count(messages, MAVLINK_MSG_ID_SCALED_IMU) == 0);
    CHECK(count(messages, MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS) == 0);  // the dialect's: when asked
    CHECK(count(messages, MAVLINK_MSG_ID_STATUSTEXT) == 1);                   // "no stored settings"
    // Level and still, board x toward the field's north: NED attitude identity, yaw 0.
    for (const auto& m : messages) {
        if (m.msgid != MAVLINK_MSG_ID_ATTITUDE) continue;
        mavlink_attitude_t att;
        mavlink_msg_attitude_decode(&m, &att);
        CHECK(std::abs(att.roll) < 0.01f);
        CHECK(std::abs(att.yaw) < 0.05f);
    }
}

TEST_CASE("every frame the application sends, whichever code packed it, takes the next sequence number") {
    Rig rig;
    mavlink_message_t read;
    mavlink_msg_param_request_read_pack_chan(255, 190, kHostChannel, &read, 1, 1, ParamId("MEKF_GYR_NOISE").text, -1);
    for (int i = 0; i < 20; ++i) {  // PARAM_VALUEs and STATUSTEXT come from another file than the streams
        hostSends(rig.link, read);
        run(rig.app, rig.clock, rig.clock.now + 20000);
    }
    const auto messages = received(rig.link);
    REQUIRE(messages.size() > 100);
    CHECK(count(messages, MAVLINK_MSG_ID_PARAM_VALUE) == 20);
    for (size_t i = 1; i < messages.size(); ++i) CHECK(uint8_t(messages[i].seq) == uint8_t(messages[i - 1].seq + 1));
}

TEST_CASE("SET_MESSAGE_INTERVAL starts a stream at the asked rate and is acknowledged") {
    Rig rig;
    mavlink_message_t command;
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &command, 1, 1, MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                       float(MAVLINK_MSG_ID_RAW_IMU), 20000.0f, 0, 0, 0, 0, 0);
    hostSends(rig.link, command);
    run(rig.app, rig.clock, 1000000);
    const auto messages = received(rig.link);
    bool acknowledged = false;
    for (const auto& m : messages) {
        if (m.msgid != MAVLINK_MSG_ID_COMMAND_ACK) continue;
        mavlink_command_ack_t ack;
        mavlink_msg_command_ack_decode(&m, &ack);
        acknowledged = ack.command == MAV_CMD_SET_MESSAGE_INTERVAL && ack.result == MAV_RESULT_ACCEPTED;
    }
    CHECK(acknowledged);
    const size_t raw = count(messages, MAVLINK_MSG_ID_RAW_IMU);
    CHECK(raw >= 49);
    CHECK(raw <= 51);
    CHECK(count(messages, MAVLINK_MSG_ID_SCALED_IMU) == 0);

    // SCALED_IMU: the still, level board reads 1000 mg up.
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &command, 1, 1, MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                       float(MAVLINK_MSG_ID_SCALED_IMU), 5000.0f, 0, 0, 0, 0, 0);  // every step
    hostSends(rig.link, command);
    run(rig.app, rig.clock, 1100000);
    bool sawScaled = false;
    for (const auto& m : received(rig.link)) {
        if (m.msgid != MAVLINK_MSG_ID_SCALED_IMU) continue;
        mavlink_scaled_imu_t imu;
        mavlink_msg_scaled_imu_decode(&m, &imu);
        sawScaled = imu.zacc == 1000 && imu.xmag == 200;  // 133 counts × 0.15 µT = 19.95 µT ≈ 200 mgauss
    }
    CHECK(sawScaled);
}

TEST_CASE("a refused PARAM_SET keeps the value and says why, a good one applies") {
    Rig rig;
    run(rig.app, rig.clock, 100000);
    received(rig.link);
    mavlink_message_t set;
    mavlink_msg_param_set_pack_chan(255, 190, kHostChannel, &set, 1, 1, ParamId("MEKF_ACC_TAU").text, 500.0f, MAV_PARAM_TYPE_REAL32);
    hostSends(rig.link, set);
    run(rig.app, rig.clock, 200000);
    auto messages = received(rig.link);
    bool told = false, echoed = false;
    for (const auto& m : messages) {
        if (m.msgid == MAVLINK_MSG_ID_STATUSTEXT) {
            mavlink_statustext_t t;
            mavlink_msg_statustext_decode(&m, &t);
            told = std::strncmp(t.text, "MEKF_ACC_TAU 500 not in 0..60", 29) == 0;
        }
        if (m.msgid == MAVLINK_MSG_ID_PARAM_VALUE) {
            mavlink_param_value_t v;
            mavlink_msg_param_value_decode(&m, &v);
            echoed = v.param_value == 3.0f;
        }
    }
    CHECK(told);
    CHECK(echoed);
    CHECK(rig.app.settings().mekf.accelerometerTimeConstant == 3.0f);

    mavlink_msg_param_set_pack_chan(255, 190, kHostChannel, &set, 1, 1, ParamId("MEKF_ACC_TAU").text, 1.5f, MAV_PARAM_TYPE_REAL32);
    hostSends(rig.link, set);
    run(rig.app, rig.clock, 300000);
    CHECK(rig.app.settings().mekf.accelerometerTimeConstant == 1.5f);
}

TEST_CASE("a board whose chip has no Classic Bluetooth refuses LNK_RADIO = SPP in one line and keeps its link") {
    // The ESP32-S3/C3's set of links (firmware/platform/esp32/chip/ble_only), as esp32_board.cpp gives it.
    FakeClock clock;
    StillImu imu{clock};
    QueueLink link;
    DeviceConfig config = testConfig();
    config.radioLinks = radioLinkBit(RadioLink::None) | radioLinkBit(RadioLink::WifiUdp) |
                        radioLinkBit(RadioLink::BluetoothLe) | radioLinkBit(RadioLink::EspNow);
    DeviceApplication app{imu, link, clock, config, nullptr};
    run(app, clock, 100000);
    received(link);
    const auto setLink = [&](int32_t value) {
        // As MAVSDK and QGroundControl send an integer parameter: INT32, bytewise.
        float wire;
        std::memcpy(&wire, &value, sizeof wire);
        mavlink_message_t set;
        mavlink_msg_param_set_pack_chan(255, 190, kHostChannel, &set, 1, 1, ParamId("LNK_RADIO").text, wire,
                                        MAV_PARAM_TYPE_INT32);
        hostSends(link, set);
        run(app, clock, clock.now + 100000);
        std::string told;
        int32_t echoed = -1;
        for (const auto& m : received(link)) {
            if (m.msgid == MAVLINK_MSG_ID_STATUSTEXT) {
                mavlink_statustext_t t;
                mavlink_msg_statustext_decode(&m, &t);
                told.assign(t.text, strnlen(t.text, sizeof t.text));
            }
            if (m.msgid == MAVLINK_MSG_ID_PARAM_VALUE) {
                const float wire = mavlink_msg_param_value_get_param_value(&m);
                std::memcpy(&echoed, &wire, sizeof echoed);
            }
        }
        return std::make_pair(told, echoed);
    };
    auto r = setLink(2);  // Bluetooth SPP
    CHECK(r.first == "LNK_RADIO 2 refused: chip has no Classic Bluetooth");
    CHECK(r.second == 0);
    CHECK(app.settings().radio.radioLink == 0);
    r = setLink(3);  // BLE: this chip has it
    CHECK(r.first.empty());
    CHECK(r.second == 3);
    CHECK(app.settings().radio.radioLink == 3);
}

TEST_CASE("parameter names fit MAVLink and are unique") {
    for (size_t i = 0; i < parameterCount(); ++i) {
        const ParameterInfo info = parameterInfo(i);
        const char* name = info.name;
        CHECK(std::strlen(name) <= 16);
        CHECK(findParameter(name) == int(i));
    }
}

TEST_CASE("fuzz: random bytes and mutated frames never crash the application nor stop it answering") {
    Rig rig;
    std::mt19937 rng(2024);
    std::uniform_int_distribution<int> byte(0, 255);
    // Valid frames of every kind the application handles, to mutate.
    std::vector<std::vector<uint8_t>> seeds;
    const auto keep = [&](const mavlink_message_t& m) {
        uint8_t buffer[MAVLINK_MAX_PACKET_LEN];
        const uint16_t n = mavlink_msg_to_send_buffer(buffer, &m);
        seeds.emplace_back(buffer, buffer + n);
    };
    mavlink_message_t m;
    mavlink_msg_param_set_pack_chan(255, 190, kHostChannel, &m, 1, 1, ParamId("MEKF_ACC_TAU").text, 2.0f, MAV_PARAM_TYPE_REAL32);
    keep(m);
    mavlink_msg_param_request_read_pack_chan(255, 190, kHostChannel, &m, 1, 1, ParamId("").text, 3);
    keep(m);
    mavlink_msg_param_request_list_pack_chan(255, 190, kHostChannel, &m, 1, 1);
    keep(m);
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &m, 1, 1, MAV_CMD_SET_MESSAGE_INTERVAL, 0, 27, 1000, 0, 0, 0, 0, 0);
    keep(m);
    mavlink_msg_timesync_pack_chan(255, 190, kHostChannel, &m, 0, 77);
    keep(m);
    for (int round = 0; round < 20000; ++round) {
        std::vector<uint8_t> chunk;
        if (round % 3 == 0) {
            const int n = 1 + byte(rng) % 64;
            for (int i = 0; i < n; ++i) chunk.push_back(uint8_t(byte(rng)));
        } else {
            chunk = seeds[size_t(byte(rng)) % seeds.size()];
            const int flips = byte(rng) % 4;
            for (int f = 0; f < flips; ++f) chunk[size_t(byte(rng)) % chunk.size()] ^= uint8_t(1 + byte(rng) % 255);
        }
        rig.link.incoming.insert(rig.link.incoming.end(), chunk.begin(), chunk.end());
        rig.clock.now += 250;
        rig.app.step();
        if (rig.link.sent.size() > 100000) rig.link.sent.clear();
    }
    CHECK(rig.app.samplesProcessed() > 900);
    // Still answering, once the parser has found its feet again (a frame can be swallowed by a
    // garbage header just before it, so send the request a few times).
    rig.link.sent.clear();
    mavlink_msg_param_request_read_pack_chan(255, 190, kHostChannel, &m, 1, 1, ParamId("MEKF_GYR_NOISE").text, -1);
    for (int i = 0; i < 3; ++i) hostSends(rig.link, m);
    run(rig.app, rig.clock, rig.clock.now + 50000);
    CHECK(count(received(rig.link), MAVLINK_MSG_ID_PARAM_VALUE) >= 1);
}

TEST_CASE("the application allocates nothing while running") {
    Rig rig;
    run(rig.app, rig.clock, 100000);
    strapdown_test::AllocationScope allocations;
    for (int i = 0; i < 2000; ++i) {
        rig.clock.now += 1000;
        rig.app.step();
        rig.link.sent.resize(0);  // keeps its capacity: no allocation from the fake either
    }
    CHECK(allocations.count() == 0);
}

TEST_CASE("the gyroscope bias is measured at start-up when still, and on MAV_CMD_PREFLIGHT_CALIBRATION") {
    Rig rig;  // the fake IMU is still, its gyroscope reading (3, 0, 0) counts
    run(rig.app, rig.clock, 2500000);
    CHECK_FALSE(rig.app.gyroCalibrating());
    CHECK(rig.app.settings().calibration.gyroscope.bias[0] == doctest::Approx(3.0f));
    bool told = false;
    for (const auto& m : received(rig.link)) {
        if (m.msgid != MAVLINK_MSG_ID_STATUSTEXT) continue;
        mavlink_statustext_t t;
        mavlink_msg_statustext_decode(&m, &t);
        told = told || std::strncmp(t.text, "gyro bias measured (save to keep): 3 0 0", 40) == 0;
    }
    CHECK(told);

    // On command, with the board turning: refused, the bias kept.
    rig.imu.turnRate = 300;  // counts: about 9 °/s
    mavlink_message_t command;
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &command, 1, 1, MAV_CMD_PREFLIGHT_CALIBRATION, 0, 1.0f, 0,
                                       0, 0, 0, 0, 0);
    hostSends(rig.link, command);
    run(rig.app, rig.clock, 5500000);
    bool refused = false;
    for (const auto& m : received(rig.link)) {
        if (m.msgid != MAVLINK_MSG_ID_STATUSTEXT) continue;
        mavlink_statustext_t t;
        mavlink_msg_statustext_decode(&m, &t);
        refused = refused || std::strncmp(t.text, "gyro bias not measured: the board moved", 39) == 0;
    }
    CHECK(refused);
    CHECK(rig.app.settings().calibration.gyroscope.bias[0] == doctest::Approx(3.0f));
}

TEST_CASE("MAV_CMD_STRAPDOWN_RESET_ESTIMATOR restarts the filter at the next sample and is acknowledged") {
    Rig rig;
    REQUIRE(rig.app.setMessageInterval(MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS, 0));  // every step
    run(rig.app, rig.clock, 500000);
    auto initialisations = [](const std::vector<mavlink_message_t>& messages) {
        size_t n = 0;
        for (const auto& m : messages) {
            if (m.msgid != MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS) continue;
            mavlink_strapdown_estimator_status_t s;
            mavlink_msg_strapdown_estimator_status_decode(&m, &s);
            n += (s.flags & STRAPDOWN_ESTIMATOR_FLAGS_INITIALIZED_NOW) != 0;
        }
        return n;
    };
    CHECK(initialisations(received(rig.link)) == 1);  // the first sample only

    mavlink_message_t command;
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &command, 1, 1, MAV_CMD_STRAPDOWN_RESET_ESTIMATOR, 0,
                                       0, 0, 0, 0, 0, 0, 0);
    hostSends(rig.link, command);
    run(rig.app, rig.clock, 1000000);
    const auto messages = received(rig.link);
    CHECK(initialisations(messages) == 1);
    bool acknowledged = false;
    for (const auto& m : messages) {
        if (m.msgid != MAVLINK_MSG_ID_COMMAND_ACK) continue;
        mavlink_command_ack_t ack;
        mavlink_msg_command_ack_decode(&m, &ack);
        acknowledged = acknowledged || (ack.command == MAV_CMD_STRAPDOWN_RESET_ESTIMATOR && ack.result == MAV_RESULT_ACCEPTED);
    }
    CHECK(acknowledged);
}

TEST_CASE("strings travel as extended parameters; secrets are set over USB only and never sent back") {
    auto extSet = [](Rig& rig, const char* name, const char* value) {
        ParamId id(name);
        char text[128] = {};
        std::memcpy(text, value, strnlen(value, 128));
        mavlink_message_t m;
        mavlink_msg_param_ext_set_pack_chan(255, 190, kHostChannel, &m, 1, 1, id.text, text, MAV_PARAM_EXT_TYPE_CUSTOM);
        hostSends(rig.link, m);
        run(rig.app, rig.clock, rig.clock.now + 20000);
        std::vector<mavlink_param_ext_ack_t> acks;
        for (const auto& r : received(rig.link)) {
            if (r.msgid != MAVLINK_MSG_ID_PARAM_EXT_ACK) continue;
            mavlink_param_ext_ack_t ack;
            mavlink_msg_param_ext_ack_decode(&r, &ack);
            acks.push_back(ack);
        }
        return acks;
    };
    SUBCASE("over the radio, text yes, secrets no") {
        Rig rig;  // the rig's link is not USB serial
        auto acks = extSet(rig, "LNK_WIFI_SSID", "field lab");
        REQUIRE(acks.size() == 1);
        CHECK(acks[0].param_result == PARAM_ACK_ACCEPTED);
        CHECK(std::string(acks[0].param_value, strnlen(acks[0].param_value, 128)) == "field lab");
        CHECK(std::string(rig.app.settings().radio.wifiSsid) == "field lab");
        acks = extSet(rig, "LNK_WIFI_PASS", "hunter22");
        REQUIRE(acks.size() == 1);
        CHECK(acks[0].param_result == PARAM_ACK_FAILED);
        CHECK(rig.app.settings().radio.wifiPassword[0] == '\0');
    }
    SUBCASE("over USB: the password is stored, read back only as 'set'; the key must be 32 hex digits") {
        FakeClock clock;
        StillImu imu{clock};
        QueueLink link;
        ArrayStorage storage;
        DeviceConfig config = testConfig();
        config.linkIsUsbSerial = true;
        DeviceApplication app{imu, link, clock, config, &storage};
        auto send = [&](const char* name, const char* value) {
            ParamId id(name);
            char text[128] = {};
            std::memcpy(text, value, strnlen(value, 128));
            mavlink_message_t m;
            mavlink_msg_param_ext_set_pack_chan(255, 190, kHostChannel, &m, 1, 1, id.text, text, MAV_PARAM_EXT_TYPE_CUSTOM);
            hostSends(link, m);
            run(app, clock, clock.now + 20000);
            uint8_t result = 255;
            std::string echoed;
            for (const auto& r : received(link)) {
                if (r.msgid != MAVLINK_MSG_ID_PARAM_EXT_ACK) continue;
                mavlink_param_ext_ack_t ack;
                mavlink_msg_param_ext_ack_decode(&r, &ack);
                result = ack.param_result;
                echoed.assign(ack.param_value, strnlen(ack.param_value, 128));
            }
            return std::make_pair(result, echoed);
        };
        auto r = send("LNK_WIFI_PASS", "hunter22");
        CHECK(r.first == PARAM_ACK_ACCEPTED);
        CHECK(r.second == "set");  // never the password itself
        CHECK(std::string(app.settings().radio.wifiPassword) == "hunter22");
        CHECK(send("LNK_ESPNOW_KEY", "00112233445566778899aabbccddeeXX").first == PARAM_ACK_FAILED);
        CHECK(app.settings().radio.espNowEncrypted == 0);
        r = send("LNK_ESPNOW_KEY", "00112233445566778899aabbccddeeff");
        CHECK(r.first == PARAM_ACK_ACCEPTED);
        CHECK(r.second == "set");
        CHECK(app.settings().radio.espNowKey[15] == 0xff);
        CHECK(app.settings().radio.espNowEncrypted == 1);
        // The list shows all three, secrets masked.
        mavlink_message_t list;
        mavlink_msg_param_ext_request_list_pack_chan(255, 190, kHostChannel, &list, 1, 1);
        hostSends(link, list);
        run(app, clock, clock.now + 20000);
        size_t values = 0;
        for (const auto& m : received(link)) {
            if (m.msgid != MAVLINK_MSG_ID_PARAM_EXT_VALUE) continue;
            mavlink_param_ext_value_t v;
            mavlink_msg_param_ext_value_decode(&m, &v);
            CHECK(std::string(v.param_value, strnlen(v.param_value, 128)).find("hunter") == std::string::npos);
            CHECK(v.param_count == 3);
            ++values;
        }
        CHECK(values == 3);
    }
}

TEST_CASE("MAV_CMD_REQUEST_MESSAGE for AUTOPILOT_VERSION answers with the version, the board and the IMU") {
    Rig rig;
    run(rig.app, rig.clock, 100000);
    received(rig.link);
    mavlink_message_t command;
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &command, 1, 1, MAV_CMD_REQUEST_MESSAGE, 0,
                                       float(MAVLINK_MSG_ID_AUTOPILOT_VERSION), 0, 0, 0, 0, 0, 0);
    hostSends(rig.link, command);
    run(rig.app, rig.clock, 200000);
    bool version = false, text = false;
    for (const auto& m : received(rig.link)) {
        if (m.msgid == MAVLINK_MSG_ID_AUTOPILOT_VERSION) {
            mavlink_autopilot_version_t v;
            mavlink_msg_autopilot_version_decode(&m, &v);
            version = v.flight_sw_version == kFlightSoftwareVersion && (v.capabilities & MAV_PROTOCOL_CAPABILITY_MAVLINK2);
        } else if (m.msgid == MAVLINK_MSG_ID_STATUSTEXT) {
            mavlink_statustext_t t;
            mavlink_msg_statustext_decode(&m, &t);
            text = text || std::strncmp(t.text, "strapdown 0.1.0 virtual board, IMU simulated IMU", 50) == 0;
        }
    }
    CHECK(version);
    CHECK(text);
}

namespace {

float bytewise(int32_t value) {
    float wire;
    std::memcpy(&wire, &value, sizeof wire);
    return wire;
}

int32_t fromBytewise(float wire) {
    int32_t value;
    std::memcpy(&value, &wire, sizeof value);
    return value;
}

// Sends a PARAM_SET; returns the PARAM_VALUE echo and the STATUSTEXT (empty when none).
std::pair<mavlink_param_value_t, std::string> setOnDevice(Rig& rig, const char* name, float wireValue, uint8_t type) {
    mavlink_message_t set;
    mavlink_msg_param_set_pack_chan(255, 190, kHostChannel, &set, 1, 1, ParamId(name).text, wireValue, type);
    hostSends(rig.link, set);
    run(rig.app, rig.clock, rig.clock.now + 20000);
    mavlink_param_value_t echo{};
    std::string text;
    for (const auto& m : received(rig.link)) {
        if (m.msgid == MAVLINK_MSG_ID_PARAM_VALUE) mavlink_msg_param_value_decode(&m, &echo);
        if (m.msgid == MAVLINK_MSG_ID_STATUSTEXT) {
            mavlink_statustext_t t;
            mavlink_msg_statustext_decode(&m, &t);
            text.assign(t.text, strnlen(t.text, sizeof t.text));
        }
    }
    return {echo, text};
}

}  // namespace

TEST_CASE("integer parameters are INT32 on the wire, bytewise; any numeric PARAM_SET is converted after the checks") {
    Rig rig;
    run(rig.app, rig.clock, 100000);
    received(rig.link);
    // MAVProxy's way: REAL32 for every parameter. The echo carries the parameter's own type.
    auto [echo, text] = setOnDevice(rig, "LNK_UDP_PORT", 14551.0f, MAV_PARAM_TYPE_REAL32);
    CHECK(text.empty());
    CHECK(rig.app.settings().udpPort == 14551);
    CHECK(echo.param_type == MAV_PARAM_TYPE_INT32);
    CHECK(fromBytewise(echo.param_value) == 14551);
    // MAVSDK's and QGroundControl's way: the declared INT32, bytewise.
    std::tie(echo, text) = setOnDevice(rig, "LNK_UDP_PORT", bytewise(14552), MAV_PARAM_TYPE_INT32);
    CHECK(rig.app.settings().udpPort == 14552);
    CHECK(fromBytewise(echo.param_value) == 14552);
    std::tie(echo, text) = setOnDevice(rig, "SD_GYRO_BOOT", 0.0f, MAV_PARAM_TYPE_REAL32);  // a one-byte setting
    CHECK(rig.app.settings().gyroBiasAtBoot == 0);
    CHECK(echo.param_type == MAV_PARAM_TYPE_INT32);
    // The checks come after the conversion: range, whole numbers, numeric types only.
    std::tie(echo, text) = setOnDevice(rig, "LNK_UDP_PORT", 70000.0f, MAV_PARAM_TYPE_REAL32);
    CHECK(text == "LNK_UDP_PORT 70000 not in 1..65535");
    CHECK(fromBytewise(echo.param_value) == 14552);
    std::tie(echo, text) = setOnDevice(rig, "LNK_UDP_PORT", 14553.5f, MAV_PARAM_TYPE_REAL32);
    CHECK(text == "LNK_UDP_PORT 14553.5: not an integer");
    std::tie(echo, text) = setOnDevice(rig, "LNK_UDP_PORT", bytewise(-5), MAV_PARAM_TYPE_INT32);
    CHECK(text == "LNK_UDP_PORT -5 not in 1..65535");
    std::tie(echo, text) = setOnDevice(rig, "LNK_UDP_PORT", 14554.0f, MAV_PARAM_TYPE_REAL64);
    CHECK(text == "LNK_UDP_PORT 14554: wrong type");
    CHECK(rig.app.settings().udpPort == 14552);
    // A float parameter: its REAL32 value as it is.
    std::tie(echo, text) = setOnDevice(rig, "MEKF_ACC_TAU", 2.5f, MAV_PARAM_TYPE_REAL32);
    CHECK(echo.param_type == MAV_PARAM_TYPE_REAL32);
    CHECK(echo.param_value == 2.5f);
}

TEST_CASE("a STATUSTEXT longer than 50 characters goes in chunks of one id; a short one alone with id 0") {
    Rig rig;
    rig.imu.turnRate = 300;  // the board turns: the boot-time gyroscope bias is refused, with a 56-character text
    run(rig.app, rig.clock, 2600000);
    std::vector<mavlink_statustext_t> texts;
    for (const auto& m : received(rig.link)) {
        if (m.msgid != MAVLINK_MSG_ID_STATUSTEXT) continue;
        mavlink_statustext_t t;
        mavlink_msg_statustext_decode(&m, &t);
        texts.push_back(t);
    }
    REQUIRE(texts.size() == 3);  // "no stored settings", then the long one in two chunks
    const uint16_t ids[3] = {texts[0].id, texts[1].id, texts[2].id};  // copies: the fields are packed
    const uint8_t chunks[2] = {texts[1].chunk_seq, texts[2].chunk_seq};
    CHECK(ids[0] == 0);
    CHECK(ids[1] != 0);
    CHECK(ids[2] == ids[1]);
    CHECK(chunks[0] == 0);
    CHECK(chunks[1] == 1);
    const std::string whole = std::string(texts[1].text, 50) + std::string(texts[2].text, strnlen(texts[2].text, 50));
    CHECK(whole == "gyro bias not measured: the board moved (keep it still)");
}

TEST_CASE("SET_MESSAGE_INTERVAL lasts until reboot, survives other settings, is not saved; SR_* is the saved rate") {
    Rig rig;
    mavlink_message_t command;
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &command, 1, 1, MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                       float(MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS), 100000.0f, 0, 0, 0, 0, 0);
    hostSends(rig.link, command);
    run(rig.app, rig.clock, 1000000);
    CHECK(count(received(rig.link), MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS) >= 9);  // 10 Hz
    setOnDevice(rig, "MEKF_ACC_TAU", 2.0f, MAV_PARAM_TYPE_REAL32);  // another setting: the rate stays
    mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &command, 1, 1, MAV_CMD_PREFLIGHT_STORAGE, 0, 1.0f, 0, 0,
                                       0, 0, 0, 0);
    hostSends(rig.link, command);
    run(rig.app, rig.clock, 2000000);
    CHECK(count(received(rig.link), MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS) >= 9);
    CHECK(rig.app.settings().streamIntervalUs[kStreamEstimatorStatus] < 0.0f);
    DeviceApplication rebooted{rig.imu, rig.link, rig.clock, testConfig(), &rig.storage};
    CHECK(rebooted.settingsLoad() == SettingsLoad::Loaded);
    CHECK(rebooted.settings().mekf.accelerometerTimeConstant == 2.0f);
    run(rebooted, rig.clock, 3000000);
    CHECK(count(received(rig.link), MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS) == 0);
}

TEST_CASE("MAVLink FTP is refused with a NAK at once, so that a client falls back to the parameter list") {
    Rig rig;
    run(rig.app, rig.clock, 100000);
    received(rig.link);
    uint8_t payload[251] = {};
    payload[0] = 5;   // seq_number 5
    payload[2] = 0;   // session
    payload[3] = 4;   // OpenFileRO
    payload[4] = 14;  // size of the path
    std::memcpy(payload + 12, "@PARAM/param.pck", 14);
    mavlink_message_t request;
    mavlink_msg_file_transfer_protocol_pack_chan(255, 190, kHostChannel, &request, 0, 1, 1, payload);
    hostSends(rig.link, request);
    run(rig.app, rig.clock, 120000);
    std::vector<mavlink_file_transfer_protocol_t> answers;
    for (const auto& m : received(rig.link)) {
        if (m.msgid != MAVLINK_MSG_ID_FILE_TRANSFER_PROTOCOL) continue;
        mavlink_file_transfer_protocol_t ftp;
        mavlink_msg_file_transfer_protocol_decode(&m, &ftp);
        answers.push_back(ftp);
    }
    REQUIRE(answers.size() == 1);
    const auto& nak = answers[0];
    CHECK(nak.target_system == 255);
    CHECK(nak.target_component == 190);
    CHECK((nak.payload[0] | nak.payload[1] << 8) == 6);  // the request's sequence number + 1
    CHECK(nak.payload[3] == 129);                        // Nak
    CHECK(nak.payload[4] == 1);
    CHECK(nak.payload[5] == 4);   // of OpenFileRO
    CHECK(nak.payload[12] == 7);  // UnknownCommand
}

TEST_CASE("an IMU that does not answer is said in a STATUSTEXT at once and every 10 s, and SYS_STATUS marks it unhealthy") {
    Rig rig;
    rig.imu.answering = false;
    auto notAnswering = [](const std::vector<mavlink_message_t>& messages, bool& unhealthy) {
        size_t n = 0;
        for (const auto& m : messages) {
            if (m.msgid == MAVLINK_MSG_ID_STATUSTEXT) {
                mavlink_statustext_t t;
                mavlink_msg_statustext_decode(&m, &t);
                n += std::string(t.text, strnlen(t.text, 50)).rfind("IMU not answering", 0) == 0;
            }
            if (m.msgid == MAVLINK_MSG_ID_SYS_STATUS)
                unhealthy = (mavlink_msg_sys_status_get_onboard_control_sensors_health(&m) & MAV_SYS_STATUS_SENSOR_3D_GYRO) == 0;
        }
        return n;
    };
    bool unhealthy = false;
    run(rig.app, rig.clock, 1000000);
    CHECK(notAnswering(received(rig.link), unhealthy) == 1);
    CHECK(unhealthy);
    run(rig.app, rig.clock, 9500000);
    CHECK(notAnswering(received(rig.link), unhealthy) == 0);  // not every step: at most one per 10 s
    run(rig.app, rig.clock, 25000000);
    CHECK(notAnswering(received(rig.link), unhealthy) == 2);  // at 10 s and 20 s, for whoever connected later
    rig.imu.answering = true;
    run(rig.app, rig.clock, 40000000);
    CHECK(notAnswering(received(rig.link), unhealthy) == 0);
    CHECK_FALSE(unhealthy);
}

TEST_CASE("the loop's 32-bit times wrap harmlessly: across 2^32 µs the streams keep their rates and the estimator its dt") {
    // The same 3 s of samples from boot and from 1.5 s before the clock's low 32 bits wrap (71.6
    // minutes): the same frames, the same attitudes.
    auto attitudes = [](uint64_t startUs, size_t& heartbeats, uint32_t& samples) {
        Rig rig;
        rig.clock.now = startUs;
        rig.imu.next = startUs + rig.imu.periodUs;
        run(rig.app, rig.clock, startUs + 3000000);
        std::vector<mavlink_attitude_quaternion_t> out;
        const auto messages = received(rig.link);
        heartbeats = count(messages, MAVLINK_MSG_ID_HEARTBEAT);
        samples = rig.app.samplesProcessed();
        for (const auto& m : messages) {
            if (m.msgid != MAVLINK_MSG_ID_ATTITUDE_QUATERNION) continue;
            mavlink_attitude_quaternion_t q;
            mavlink_msg_attitude_quaternion_decode(&m, &q);
            out.push_back(q);
        }
        return out;
    };
    size_t heartbeatsFromBoot = 0, heartbeatsAcross = 0;
    uint32_t samplesFromBoot = 0, samplesAcross = 0;
    const auto fromBoot = attitudes(0, heartbeatsFromBoot, samplesFromBoot);
    const auto across = attitudes((uint64_t(1) << 32) - 1500000, heartbeatsAcross, samplesAcross);
    CHECK(samplesAcross == 600);
    CHECK(samplesAcross == samplesFromBoot);
    CHECK(heartbeatsFromBoot == 4);  // at once, then on the clock's whole seconds: 1, 2 and 3 s
    CHECK(heartbeatsAcross == 3);    // at once, then every second from there: across the wrap too
    REQUIRE(across.size() == fromBoot.size());
    REQUIRE(across.size() == 600);
    for (size_t i = 0; i < across.size(); ++i) {
        CHECK(across[i].q1 == fromBoot[i].q1);
        CHECK(across[i].q2 == fromBoot[i].q2);
        CHECK(across[i].q3 == fromBoot[i].q3);
        CHECK(across[i].q4 == fromBoot[i].q4);
    }
}

// What EstimatorBank relies on (estimators/<mekf|all>/estimator_bank.hpp): a MEKF built with
// parameters is the one built with the defaults and then set with them (its reset() reads none),
// step for step, bit for bit — so the bank builds it with the settings' directly.
TEST_CASE("a MEKF built with parameters runs as one built with the defaults and then set") {
    MultiplicativeKalmanFilterParameters p;
    p.gyroscopeNoise *= 1.7f;
    p.accelerometerNoise *= 0.6f;
    p.initialTiltSigma *= 2.0f;
    p.initialHeadingSigma *= 0.5f;
    p.initialBiasSigma *= 3.0f;
    p.gravity = 9.78f;
    p.restMinimumTime *= 0.5f;
    p.magnetometerNoise *= 1.3f;
    MultiplicativeKalmanFilter built(p);
    MultiplicativeKalmanFilter set;
    set.setParameters(p);
    std::mt19937 rng(7);
    std::normal_distribution<float> noise(0.0f, 1.0f);
    for (int k = 0; k < 3000; ++k) {
        const bool moving = (k / 400) % 2 == 1;
        const Vector3T<float> gyr(0.01f * noise(rng) + (moving ? 0.5f : 0.0f), 0.01f * noise(rng), 0.01f * noise(rng) + 0.003f);
        const Vector3T<float> acc(0.05f * noise(rng) + (moving ? 1.0f : 0.0f), 0.05f * noise(rng), 9.81f + 0.05f * noise(rng));
        const Vector3T<float> mag(20.0f + 0.3f * noise(rng), 0.3f * noise(rng), -45.0f + 0.3f * noise(rng));
        const uint16_t a = k % 3 ? built.update(gyr, acc, mag, 0.005f) : built.update(gyr, acc, 0.005f);
        const uint16_t b = k % 3 ? set.update(gyr, acc, mag, 0.005f) : set.update(gyr, acc, 0.005f);
        REQUIRE(a == b);
        REQUIRE(std::memcmp(built.quaternion().data(), set.quaternion().data(), 4 * sizeof(float)) == 0);
        REQUIRE(std::memcmp(built.covariance().data(), set.covariance().data(), 36 * sizeof(float)) == 0);
        REQUIRE(std::memcmp(built.gyroscopeBias().data(), set.gyroscopeBias().data(), 3 * sizeof(float)) == 0);
    }
}
