// The application as the ATmega328P builds it in what it answers (firmware/app/extras/minimal,
// compiled natively here: tests/app/CMakeLists.txt): it leaves out what its left_out.txt lists
// and keeps what the Strapdown host needs (the host's connect, params, calibrate, gui and record
// paths; tests/avr runs the same on the simulated chip).
#include <doctest/doctest.h>

#include "protocol/mavlink.hpp"

#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "app/device_application.hpp"
#include "app/parameter_table.hpp"
#include "app/stream_table.hpp"
#include "device_extras.hpp"
#include "fake_platform.hpp"
#include "host_side.hpp"
#include "platform/posix/simulated_imu.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {

static_assert(!DeviceExtras::kTimesync && !DeviceExtras::kProtocolVersion && !DeviceExtras::kMessageIntervalReply &&
                  !DeviceExtras::kFileTransferNak && !DeviceExtras::kScaledImu,
              "this test is built with firmware/app/extras/minimal");

struct Rig {
    FakeClock clock;
    StillImu imu{clock};
    QueueLink link;
    ArrayStorage storage;
    DeviceApplication app{imu, link, clock, testConfig(), &storage};

    void run(uint64_t forUs) {
        const uint64_t until = clock.now + forUs;
        while (clock.now < until) {
            clock.now += 1000;
            app.step();
        }
    }
    void send(const mavlink_message_t& message) { hostSends(link, message); }
    std::vector<mavlink_message_t> received() { return strapdown_test::received(link); }
    // The COMMAND_ACK's result of `command` (−1 if none), and the messages that came with it.
    int command(uint16_t id, float param1, float param2, std::vector<mavlink_message_t>& answers) {
        mavlink_message_t request;
        mavlink_msg_command_long_pack_chan(255, 190, kHostChannel, &request, 1, 1, id, 0, param1, param2, 0, 0, 0, 0, 0);
        send(request);
        run(20000);
        answers = received();
        for (const auto& m : answers)
            if (m.msgid == MAVLINK_MSG_ID_COMMAND_ACK && mavlink_msg_command_ack_get_command(&m) == id)
                return mavlink_msg_command_ack_get_result(&m);
        return -1;
    }
};

size_t count(const std::vector<mavlink_message_t>& messages, uint32_t id) {
    size_t n = 0;
    for (const auto& m : messages) n += m.msgid == id;
    return n;
}

}  // namespace

TEST_CASE("minimal extras: TIMESYNC and MAVLink FTP go unanswered") {
    Rig rig;
    rig.run(100000);
    rig.received();
    mavlink_message_t sync;
    mavlink_msg_timesync_pack_chan(255, 190, kHostChannel, &sync, 0, 123456789);
    rig.send(sync);
    uint8_t payload[251] = {};
    payload[0] = 5;
    payload[3] = 4;  // OpenFileRO
    mavlink_message_t ftp;
    mavlink_msg_file_transfer_protocol_pack_chan(255, 190, kHostChannel, &ftp, 0, 1, 1, payload);
    rig.send(ftp);
    rig.run(50000);
    const auto messages = rig.received();
    CHECK(count(messages, MAVLINK_MSG_ID_TIMESYNC) == 0);
    CHECK(count(messages, MAVLINK_MSG_ID_FILE_TRANSFER_PROTOCOL) == 0);
    CHECK(count(messages, MAVLINK_MSG_ID_ATTITUDE_QUATERNION) > 0);  // and it runs on
}

TEST_CASE("minimal extras: PROTOCOL_VERSION and GET_MESSAGE_INTERVAL are refused as unsupported, with nothing sent") {
    Rig rig;
    rig.run(100000);
    rig.received();
    std::vector<mavlink_message_t> answers;
    CHECK(rig.command(MAV_CMD_REQUEST_PROTOCOL_VERSION, 1, 0, answers) == MAV_RESULT_UNSUPPORTED);
    CHECK(count(answers, MAVLINK_MSG_ID_PROTOCOL_VERSION) == 0);
    CHECK(rig.command(MAV_CMD_REQUEST_MESSAGE, float(MAVLINK_MSG_ID_PROTOCOL_VERSION), 0, answers) == MAV_RESULT_UNSUPPORTED);
    CHECK(count(answers, MAVLINK_MSG_ID_PROTOCOL_VERSION) == 0);
    CHECK(rig.command(MAV_CMD_GET_MESSAGE_INTERVAL, float(MAVLINK_MSG_ID_ATTITUDE), 0, answers) == MAV_RESULT_UNSUPPORTED);
    CHECK(count(answers, MAVLINK_MSG_ID_MESSAGE_INTERVAL) == 0);
}

TEST_CASE("minimal extras: no SCALED_IMU stream; the streams the host asks for are kept") {
    Rig rig;
    rig.run(100000);
    rig.received();
    std::vector<mavlink_message_t> answers;
    CHECK(rig.command(MAV_CMD_SET_MESSAGE_INTERVAL, float(MAVLINK_MSG_ID_SCALED_IMU), 10000, answers) == MAV_RESULT_DENIED);
    CHECK(rig.command(MAV_CMD_REQUEST_MESSAGE, float(MAVLINK_MSG_ID_SCALED_IMU), 0, answers) == MAV_RESULT_UNSUPPORTED);
    // What the host's connect asks for (dialect_streams.py) and calibrate records (RAW_IMU).
    CHECK(rig.command(MAV_CMD_SET_MESSAGE_INTERVAL, float(MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS), 20000, answers) ==
          MAV_RESULT_ACCEPTED);
    CHECK(rig.command(MAV_CMD_SET_MESSAGE_INTERVAL, float(MAVLINK_MSG_ID_RAW_IMU), 10000, answers) == MAV_RESULT_ACCEPTED);
    rig.run(1100000);  // the heartbeat and SYS_STATUS are 1 Hz
    const auto messages = rig.received();
    CHECK(count(messages, MAVLINK_MSG_ID_SCALED_IMU) == 0);
    CHECK(count(messages, MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS) >= 50);
    CHECK(count(messages, MAVLINK_MSG_ID_RAW_IMU) >= 100);
    for (uint32_t id : {MAVLINK_MSG_ID_HEARTBEAT, MAVLINK_MSG_ID_SYS_STATUS, MAVLINK_MSG_ID_ATTITUDE_QUATERNION,
                        MAVLINK_MSG_ID_ATTITUDE, MAVLINK_MSG_ID_HIGHRES_IMU})
        CHECK(count(messages, id) > 0);
}

TEST_CASE("minimal extras: the version is answered as everywhere (strapdown flash's check)") {
    Rig rig;
    rig.run(100000);
    rig.received();
    std::vector<mavlink_message_t> answers;
    CHECK(rig.command(MAV_CMD_REQUEST_MESSAGE, float(MAVLINK_MSG_ID_AUTOPILOT_VERSION), 0, answers) == MAV_RESULT_ACCEPTED);
    CHECK(count(answers, MAVLINK_MSG_ID_AUTOPILOT_VERSION) == 1);
    bool text = false;
    for (const auto& m : answers) {
        if (m.msgid != MAVLINK_MSG_ID_STATUSTEXT) continue;
        mavlink_statustext_t t;
        mavlink_msg_statustext_decode(&m, &t);
        text = text || std::strncmp(t.text, "strapdown ", 10) == 0;
    }
    CHECK(text);
}

TEST_CASE("minimal extras: no SR_SCALED_IMU parameter, listed or found; every other stream's sets its stream") {
    CHECK(findParameter("SR_SCALED_IMU") < 0);
    for (const StreamInfo& stream : kStreams) {
        if (stream.id == kStreamScaledImu) continue;
        const int index = findParameter(stream.parameter);
        REQUIRE(index >= 0);
        CHECK(streamOfParameter(size_t(index)) == int(stream.id));
    }
    // The whole list as the host reads it (PARAM_REQUEST_LIST): every parameter of the table, that one not.
    Rig rig;
    rig.run(100000);
    rig.received();
    mavlink_message_t request;
    mavlink_msg_param_request_list_pack_chan(255, 190, kHostChannel, &request, 1, 1);
    rig.send(request);
    std::set<std::string> names;
    uint16_t announced = 0;
    for (int pass = 0; pass < 50 && names.size() < parameterCount(); ++pass) {
        rig.run(20000);
        for (const auto& m : rig.received()) {
            if (m.msgid != MAVLINK_MSG_ID_PARAM_VALUE) continue;
            mavlink_param_value_t value;
            mavlink_msg_param_value_decode(&m, &value);
            names.insert(std::string(value.param_id, strnlen(value.param_id, 16)));
            announced = value.param_count;
        }
    }
    CHECK(announced == parameterCount());
    CHECK(names.size() == parameterCount());
    CHECK(names.count("SR_SCALED_IMU") == 0);
    CHECK(names.count("SR_RAW_IMU") == 1);
    CHECK(names.count("SR_EST_STATUS") == 1);
}
