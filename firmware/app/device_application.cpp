#include "app/device_application.hpp"

#include <strapdown/mavlink.h>

namespace strapdown {
namespace {
constexpr int64_t kEveryStep = 0;
constexpr int64_t kOff = -1;
}  // namespace

DeviceApplication::DeviceApplication(Imu& imu, Link& link, const Clock& clock, const DeviceConfig& config)
    : imu_(imu), link_(link), clock_(clock), config_(config),
      frames_(config.systemId, config.componentId, config.channel),
      streams_{
          {MAVLINK_MSG_ID_HEARTBEAT, 1000000, 0},
          {MAVLINK_MSG_ID_SYS_STATUS, 1000000, 0},
          {MAVLINK_MSG_ID_ATTITUDE_QUATERNION, kEveryStep, 0},
          {MAVLINK_MSG_ID_ATTITUDE, kEveryStep, 0},
          {MAVLINK_MSG_ID_HIGHRES_IMU, kEveryStep, 0},
          {MAVLINK_MSG_ID_RAW_IMU, kOff, 0},  // on request, for calibration
          {MAVLINK_MSG_ID_STRAPDOWN_ESTIMATOR_STATUS, 100000, 0},
      },
      lastOutput_{}, lastRaw_{} {
    lastAcc_.setZero();
    lastGyr_.setZero();
    lastMag_.setZero();
}

bool DeviceApplication::setMessageInterval(uint32_t messageId, int64_t intervalUs) {
    for (Stream& s : streams_) {
        if (s.messageId == messageId) {
            s.intervalUs = intervalUs < 0 ? kOff : intervalUs;
            s.nextDueUs = 0;
            return true;
        }
    }
    return false;
}

void DeviceApplication::send(const uint8_t* frame, size_t length) {
    if (length == 0) return;
    const size_t written = link_.write(frame, length);
    if (written < length) bytesDropped_ += uint32_t(length - written);
}

bool DeviceApplication::due(Stream& stream, uint64_t nowUs, bool sampleStep) {
    if (stream.intervalUs < 0) return false;
    if (stream.intervalUs == kEveryStep) return sampleStep;
    if (nowUs < stream.nextDueUs) return false;
    // Keep the phase, but never try to catch up a backlog (after a stall, one frame, not many).
    stream.nextDueUs += uint64_t(stream.intervalUs);
    if (stream.nextDueUs <= nowUs) stream.nextDueUs = nowUs + uint64_t(stream.intervalUs);
    return true;
}

void DeviceApplication::processSample(const RawImuSample& raw) {
    const Vector3T<float> rawAcc(raw.accelerometer[0], raw.accelerometer[1], raw.accelerometer[2]);
    const Vector3T<float> rawGyr(raw.gyroscope[0], raw.gyroscope[1], raw.gyroscope[2]);
    const Vector3T<float> rawMag(raw.magnetometer[0], raw.magnetometer[1], raw.magnetometer[2]);
    lastAcc_ = compensateAccelerometer<float>(config_.calibration.accelerometer, rawAcc);
    lastGyr_ = compensateGyroscope<float>(config_.calibration.gyroscope, rawGyr);
    lastMag_ = compensateMagnetometer<float>(config_.calibration.magnetometer, rawMag);
    const float dt = haveSample_ ? float(raw.timeUsec - lastSampleUs_) * 1e-6f : config_.nominalSamplePeriod;

    const uint64_t start = clock_.nanoseconds();
    uint16_t flags;
    Vector4T<float> q;
    Vector3T<float> bias;
    if (config_.estimator == EstimatorKind::Mekf) {
        flags = raw.hasMagnetometer ? mekf_.update(lastGyr_, lastAcc_, lastMag_, dt) : mekf_.update(lastGyr_, lastAcc_, dt);
        q = mekf_.quaternion();
        bias = mekf_.gyroscopeBias();
    } else {
        flags = raw.hasMagnetometer ? aquaKf_.update(lastGyr_, lastAcc_, lastMag_, dt) : aquaKf_.update(lastGyr_, lastAcc_, dt);
        q = aquaKf_.quaternion();
        bias = aquaKf_.gyroscopeBias();
    }
    lastExecutionTimeUs_ = float(clock_.nanoseconds() - start) * 1e-3f;

    lastOutput_.timeUsec = raw.timeUsec;
    lastOutput_.quaternion = q;
    lastOutput_.angularRate = lastGyr_ - bias;
    lastOutput_.gyroscopeBias = bias;
    lastOutput_.executionTimeUs = lastExecutionTimeUs_;
    lastOutput_.flags = flags;
    lastOutput_.estimator = uint8_t(config_.estimator);
    lastRaw_ = raw;
    lastSampleUs_ = raw.timeUsec;
    haveSample_ = true;
    ++samples_;
}

bool DeviceApplication::step() {
    handleIncoming();
    RawImuSample raw;
    const bool sampled = imu_.read(raw);
    if (sampled) processSample(raw);
    const uint64_t now = clock_.microseconds();
    uint8_t frame[kMaximumFrameLength];
    const bool initialised = (lastOutput_.flags & kFlagInitialized) != 0;
    if (due(streams_[kStreamHeartbeat], now, sampled))
        send(frame, frames_.heartbeat(frame, sizeof frame, initialised ? MAV_STATE_ACTIVE : MAV_STATE_STANDBY));
    if (due(streams_[kStreamSysStatus], now, sampled)) {
        // Load: the estimator's share of one sample period, per mille.
        const float load = lastExecutionTimeUs_ / (config_.nominalSamplePeriod * 1e6f) * 1000.0f;
        send(frame, frames_.sysStatus(uint16_t(load > 1000.0f ? 1000.0f : load), imu_.healthy(),
                                      lastRaw_.hasMagnetometer, 0, frame, sizeof frame));
    }
    if (!haveSample_) return sampled;
    if (due(streams_[kStreamAttitudeQuaternion], now, sampled) && initialised)
        send(frame, frames_.attitudeQuaternion(lastOutput_, frame, sizeof frame));
    if (due(streams_[kStreamAttitude], now, sampled) && initialised)
        send(frame, frames_.attitude(lastOutput_, frame, sizeof frame));
    if (due(streams_[kStreamHighresImu], now, sampled))
        send(frame, frames_.highresImu(lastRaw_.timeUsec, lastAcc_, lastGyr_, lastMag_, lastRaw_.hasMagnetometer, frame,
                                       sizeof frame));
    if (due(streams_[kStreamRawImu], now, sampled))
        send(frame, frames_.rawImu(lastRaw_.timeUsec, lastRaw_.accelerometer, lastRaw_.gyroscope, lastRaw_.magnetometer,
                                   frame, sizeof frame));
    if (due(streams_[kStreamEstimatorStatus], now, sampled))
        send(frame, frames_.estimatorStatus(lastOutput_, frame, sizeof frame));
    return sampled;
}

void DeviceApplication::handleIncoming() {
    uint8_t buffer[128];
    for (int rounds = 0; rounds < 8; ++rounds) {  // bounded: the loop must keep its rate
        const size_t n = link_.read(buffer, sizeof buffer);
        if (n == 0) return;
        for (size_t i = 0; i < n; ++i) {
            mavlink_message_t message;
            mavlink_status_t status;
            if (mavlink_parse_char(config_.channel, buffer[i], &message, &status) == MAVLINK_FRAMING_OK)
                handleMessage(&message);
        }
    }
}

void DeviceApplication::handleMessage(const void* raw) {
    const mavlink_message_t& message = *static_cast<const mavlink_message_t*>(raw);
    uint8_t frame[kMaximumFrameLength];
    switch (message.msgid) {
        case MAVLINK_MSG_ID_COMMAND_LONG: {
            mavlink_command_long_t command;
            mavlink_msg_command_long_decode(&message, &command);
            if (command.target_system != config_.systemId && command.target_system != 0) return;
            uint8_t result = MAV_RESULT_UNSUPPORTED;
            if (command.command == MAV_CMD_SET_MESSAGE_INTERVAL) {
                const float interval = command.param2;  // µs; −1 off; 0 default
                const int64_t us = interval < 0.0f ? kOff : int64_t(interval);
                result = setMessageInterval(uint32_t(command.param1), us) ? MAV_RESULT_ACCEPTED : MAV_RESULT_DENIED;
            }
            send(frame, frames_.commandAck(command.command, result, message.sysid, message.compid, frame, sizeof frame));
            break;
        }
        case MAVLINK_MSG_ID_TIMESYNC: {
            mavlink_timesync_t sync;
            mavlink_msg_timesync_decode(&message, &sync);
            if (sync.tc1 == 0) {  // a request: answer with our clock, echoing theirs
                const int64_t nowNs = int64_t(clock_.microseconds()) * 1000;
                send(frame, frames_.timesync(nowNs, sync.ts1, frame, sizeof frame));
            }
            break;
        }
        default:
            break;
    }
}

}  // namespace strapdown
