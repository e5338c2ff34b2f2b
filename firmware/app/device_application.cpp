#include "app/device_application.hpp"

#include <cstddef>
#include <cstring>
#include <new>
#include <type_traits>

#include "app/device_commands.hpp"
#include "app/firmware_version.hpp"
#include "app/number_text.hpp"
#include "app/parameter_table.hpp"
#include "app/sample_counts.hpp"
#include "app/status_text.hpp"
#include "device_extras.hpp"  // this build's: firmware/app/extras/<full|minimal>/, on the include path
#include "protocol/mavlink.hpp"

namespace strapdown {

KeptDeviceConfig::KeptDeviceConfig() : boardName(SD_TEXT("virtual board")), imuName(SD_TEXT("simulated IMU")) {}

DeviceSettings defaultSettings(const BoardDefaults& defaults) {
    DeviceSettings settings;
    settings.estimator = defaults.estimator;
    settings.sampleRateHz = defaults.sampleRateHz;
    settings.serialBaud = defaults.serialBaud;
    // Each model made where it is kept: the returned prvalue initialises the member (a placement
    // new of it; an assignment was a temporary on the stack, 132 bytes on the AVR, and its copy).
    SensorCalibration& calibration = settings.calibration;
    ::new (&calibration.accelerometer) AccelerometerCalibration(makeAccelerometerCalibration(defaults.accelerometerSensitivity));
    ::new (&calibration.gyroscope) GyroscopeCalibration(makeGyroscopeCalibration(defaults.gyroscopeSensitivity));
    ::new (&calibration.magnetometer) MagnetometerCalibration(makeMagnetometerCalibration(defaults.magnetometerSensitivity));
    return settings;
}

DeviceApplication::DeviceApplication(Imu& imu, Link& link, const Clock& clock, const DeviceConfig& config,
                                     Storage* storage)
    : imu_(imu), clock_(clock), config_(config), storage_(storage), settings_(defaultSettings(config.defaults)),
      settingsLoad_(loadSettings(storage, settings_)),
      outbox_(link, config.systemId, config.componentId, config.channel),
      parameters_(outbox_, config.radioLinks), receiver_(config.channel), estimators_(settings_), state_() {
    applySettings(settings_.estimator, StreamSchedule::kAll);
    applySigning();
    if (settings_.gyroBiasAtBoot) gyroCalibration_.start();
}

void DeviceApplication::finishGyroCalibration(GyroCalibrationStep result, const float bias[3]) {
    if (result == GyroCalibrationStep::Moved)
        outbox_.statusText(MAV_SEVERITY_WARNING, SD_TEXT("gyro bias not measured: the board moved (keep it still)"));
    if (result != GyroCalibrationStep::Measured) return;
    std::memcpy(settings_.calibration.gyroscope.bias, bias, sizeof settings_.calibration.gyroscope.bias);
    StatusText text;
    gyroBiasText(text, bias);
    outbox_.statusText(MAV_SEVERITY_INFO, text);
    for (size_t axis = 0; axis < 3; ++axis)
        parameters_.sendParameter(
            settings_, size_t(findParameterAt(offsetof(DeviceSettings, calibration.gyroscope.bias) + axis * sizeof(float))));
}

// What the in-use calibrations did, told to the host: a STATUSTEXT, and the parameters changed.
void DeviceApplication::reportInUseCalibration(uint8_t events) {
    StatusText text;
    if (events & InUseCalibration::kHardIronAccepted) {
        inUse_.describe(InUseCalibration::kHardIronAccepted, text, sizeof text, appendText, appendNumber);
        outbox_.statusText(MAV_SEVERITY_NOTICE, text);
        for (size_t axis = 0; axis < 3; ++axis)
            parameters_.sendParameter(settings_, size_t(findParameterAt(offsetof(DeviceSettings, calibration.magnetometer.bias) +
                                                                        axis * sizeof(float))));
    }
    if (events & InUseCalibration::kThermalProgress) {
        inUse_.describe(InUseCalibration::kThermalProgress, text, sizeof text, appendText, appendNumber);
        outbox_.statusText(MAV_SEVERITY_INFO, text);
    }
}

// Only where the build signs: elsewhere apply() does nothing, and the clock's virtual call for its
// argument would still be made.
void DeviceApplication::applySigning() {
    if (DeviceSigning::kAvailable) signing_.apply(settings_, outbox_.channel(), clock_.microseconds());
}

void DeviceApplication::handleSetupSigning(const ReceivedFrame& message) {
    if (!DeviceSigning::kAvailable) {
        // Refused for its target alone: that byte read from the payload (0 if MAVLink 2 dropped it
        // as a trailing zero, as decode() has it), not the 42-byte struct on handleMessage's stack.
        constexpr size_t kTarget = offsetof(mavlink_setup_signing_t, target_system);
        if (!outbox_.addressedToUs(message.length > kTarget ? message.payload[kTarget] : 0)) return;
        outbox_.statusText(MAV_SEVERITY_WARNING, SD_TEXT("signing: not in this build (USB serial only)"));
        return;
    }
    mavlink_setup_signing_t setup;
    decode(message, setup);
    if (!outbox_.addressedToUs(setup.target_system)) return;
    const SigningSetup result = DeviceSigning::setup(setup, wired(), settings_);
    if (result == SigningSetup::Refused) {
        state_.refusedSigningSetups.increment();
        outbox_.statusText(MAV_SEVERITY_WARNING, SD_TEXT("signing key refused: only over USB serial"));
        return;
    }
    const bool saved = saveSettings(storage_, settings_);
    applySigning();
    outbox_.statusText(MAV_SEVERITY_INFO, result == SigningSetup::On
                                              ? (saved ? SD_TEXT("signing on, key saved") : SD_TEXT("signing on, key NOT saved: no storage"))
                                              : SD_TEXT("signing off"));
}

void DeviceApplication::applySettings(uint8_t previousEstimator, int stream) {
    if (stream >= 0) streams_.apply(settings_, stream);  // a rate set at run time stays, but for a changed SR_*
    estimators_.setParameters(settings_);
    if (settings_.estimator != previousEstimator) estimators_.reset();  // the other filter starts afresh from AQUA
}

bool DeviceApplication::setMessageInterval(uint32_t messageId, int64_t intervalUs) {
    return streams_.setInterval(messageId, intervalUs);
}

int64_t DeviceApplication::messageIntervalUs(uint32_t messageId) const {
    const int stream = StreamSchedule::find(messageId);
    if (stream < 0) return 0;  // MESSAGE_INTERVAL's "not available"
    const int64_t interval = streams_.interval(StreamId(stream));
    if (interval == StreamSchedule::kEveryStep) return StreamSchedule::intervalOf(1e6f / settings_.sampleRateHz + 0.5f);
    return interval;
}

// The estimator's update is the deepest stack path of the smallest board (the ATmega328P), and this
// frame lies under it: the raw vectors are scoped to the compensation, and the estimator writes its
// quaternion and bias straight into state_.lastOutput, not into locals.
void DeviceApplication::processSample(const RawImuSample& raw) {
    state_.lastAcc = compensateAccelerometer<float>(settings_.calibration.accelerometer, countsOf(raw.accelerometer));
    state_.lastGyr = InUseCalibration::compensateGyroscope(settings_.calibration.gyroscope, settings_.inUse, raw);  // eq. 4, b(T)
    state_.lastMag = compensateMagnetometer<float>(settings_.calibration.magnetometer, countsOf(raw.magnetometer));
    // The difference of the low 32 bits: exact across their wrap (a gap of 71 minutes would not be).
    float dt = config_.nominalSamplePeriod;
    if (state_.haveSample) dt = float(uint32_t(raw.timeUsec) - uint32_t(state_.lastRaw.timeUsec)) * 1e-6f;

    const uint32_t start = uint32_t(clock_.nanoseconds());  // an update takes far less than the 4.3 s these wrap in
    const uint16_t flags = estimators_.update(settings_.estimator, state_.lastGyr, state_.lastAcc, raw.hasMagnetometer ? &state_.lastMag : nullptr,
                                              dt, state_.lastOutput.quaternion, state_.lastOutput.gyroscopeBias);
    state_.lastExecutionTimeUs = float(uint32_t(clock_.nanoseconds()) - start) * 1e-3f;

    state_.lastOutput.flags = flags;
    state_.lastOutput.estimator = EstimatorBank::resolve(settings_.estimator);
    if (gyroCalibration_.running()) {
        float gyroBias[3];
        const GyroCalibrationStep result = gyroCalibration_.step(raw, state_.lastGyr, state_.lastAcc, dt, gyroBias);
        if (result != GyroCalibrationStep::Running) finishGyroCalibration(result, gyroBias);
    }
    if (const uint8_t events = inUse_.observe(settings_.inUse, settings_.calibration.magnetometer, raw, state_.lastGyr, state_.lastAcc,
                                              state_.lastMag, dt))
        reportInUseCalibration(events);
    state_.lastRaw = raw;
    state_.haveSample = true;
    ++state_.samples;
}

bool DeviceApplication::step() {
    if (DeviceSigning::enabled(settings_)) signing_.advance(settings_, clock_.microseconds());
    if (!state_.settingsReported) {
        state_.settingsReported = true;
        const bool bad = settingsLoad_ == SettingsLoad::Corrupt || settingsLoad_ == SettingsLoad::OtherVersion;
        reportSettingsLoad(bad ? MAV_SEVERITY_WARNING : MAV_SEVERITY_INFO, settingsLoad_);
    }
    handleIncoming();
    parameters_.continueList(settings_);
    RawImuSample raw;
    const bool sampled = imu_.read(raw);
    if (sampled) processSample(raw);
    const uint32_t now = uint32_t(clock_.microseconds());
    warnWhileImuUnhealthy(now);
    publishDue(now, sampled);
    return sampled;
}

// Out of line: the boot's report and MAV_CMD_PREFLIGHT_STORAGE's load share it, and with it one
// inlined copy of describe()'s choice of text, not two.
[[gnu::noinline]] void DeviceApplication::reportSettingsLoad(uint8_t severity, SettingsLoad result) {
    outbox_.statusText(severity, describe(result));
}

// SYS_STATUS carries the IMU's health bit, but a user watching a console or a ground station's
// message list needs words: a sensor that does not answer (wiring, power, address) is said in a
// STATUSTEXT at once and again every 10 s, so one connecting later still reads it.
void DeviceApplication::warnWhileImuUnhealthy(uint32_t now) {
    if (imu_.healthy()) return;
    if (state_.imuWarned && now - state_.imuWarnedUs < 10000000u) return;
    state_.imuWarned = true;
    state_.imuWarnedUs = now;
    outbox_.statusText(MAV_SEVERITY_CRITICAL, SD_TEXT("IMU not answering: check wiring, power, address"));
}

// The streams in their table's order; the heartbeat and SYS_STATUS before the first sample too.
// A stream is asked whether it is due only when it could be sent (its schedule then moves on).
void DeviceApplication::publishDue(uint32_t now, bool sampled) {
    for (uint8_t id = 0; id < kStreamCount; ++id) {
        if (id >= kStreamAttitudeQuaternion && !state_.haveSample) return;
        if (streams_.due(StreamId(id), now, sampled)) publish(StreamId(id));
    }
}

// The last sample's rate with the estimated bias removed: from the two kept, not a third vector
// (the same subtraction of the same floats, so the same value, now or when it was computed).
// A loop, not Eigen's three unrolled subtractions: each is a libgcc call with its registers loaded.
// Inlined: its one caller is publish(), for the two attitude streams.
Vector3T<float> DeviceApplication::angularRate() const {
    Vector3T<float> rate;
    for (int axis = 0; axis < 3; ++axis) rate[axis] = state_.lastGyr[axis] - state_.lastOutput.gyroscopeBias[axis];
    return rate;
}

// Out of line, as are the other senders, with a frame the size of the largest telemetry frame
// (kTelemetryFrameLength, 91 bytes, not MAVLink's 280): it sits on the stack under one frame's
// packing only, not under publishDue's whole pass — which on the ATmega328P was its deepest path.
[[gnu::noinline]] void DeviceApplication::publish(StreamId stream) {
    uint8_t frame[kTelemetryFrameLength];
    const bool initialised = (state_.lastOutput.flags & kFlagInitialized) != 0;
    size_t length = 0;
    switch (stream) {
        case kStreamHeartbeat:
            length = outbox_.frames().heartbeat(frame, sizeof frame, initialised ? MAV_STATE_ACTIVE : MAV_STATE_STANDBY);
            break;
        case kStreamSysStatus: {
            // Load: the estimator's share of one sample period, per mille.
            const float load = state_.lastExecutionTimeUs / (config_.nominalSamplePeriod * 1e6f) * 1000.0f;
            length = outbox_.frames().sysStatus(uint16_t(load > 1000.0f ? 1000.0f : load), imu_.healthy(), state_.lastRaw.hasMagnetometer, 0,
                                       rejectedSignatures(), outbox_.bytesDropped(), outbox_.link().packetsLost(), frame,
                                       sizeof frame);
            break;
        }
        case kStreamAttitudeQuaternion:
        case kStreamAttitude: {  // the same inputs: one rate, one call
            if (!initialised) break;
            const Vector3T<float> rate = angularRate();
            const TelemetryFrames& frames = outbox_.frames();
            length = stream == kStreamAttitude
                         ? frames.attitude(state_.lastRaw.timeUsec, state_.lastOutput.quaternion, rate, frame, sizeof frame)
                         : frames.attitudeQuaternion(state_.lastRaw.timeUsec, state_.lastOutput.quaternion, rate, frame, sizeof frame);
            break;
        }
        case kStreamHighresImu:
            length = outbox_.frames().highresImu(state_.lastRaw.timeUsec, state_.lastAcc, state_.lastGyr, state_.lastMag, state_.lastRaw.hasMagnetometer, frame,
                                        sizeof frame, state_.lastRaw.hasTemperature, state_.lastRaw.temperature);
            break;
        case kStreamRawImu:
            length = outbox_.frames().rawImu(state_.lastRaw.timeUsec, state_.lastRaw.accelerometer, state_.lastRaw.gyroscope, state_.lastRaw.magnetometer,
                                    frame, sizeof frame, state_.lastRaw.hasTemperature, state_.lastRaw.temperature);
            break;
        case kStreamScaledImu: {
            if (!DeviceExtras::kScaledImu) break;
            // The nominal calibration (BoardDefaults) is the counts times the sensitivity, per axis.
            const BoardDefaults& nominal = config_.defaults;
            length = outbox_.frames().scaledImu(state_.lastRaw.timeUsec, state_.lastRaw.accelerometer, state_.lastRaw.gyroscope, state_.lastRaw.magnetometer,
                                       nominal.accelerometerSensitivity, nominal.gyroscopeSensitivity,
                                       nominal.magnetometerSensitivity, frame, sizeof frame, state_.lastRaw.hasTemperature,
                                       state_.lastRaw.temperature);
            break;
        }
        case kStreamEstimatorStatus:
            length = outbox_.frames().estimatorStatus(state_.lastRaw.timeUsec, state_.lastOutput, state_.lastExecutionTimeUs, frame, sizeof frame);
            break;
        default:
            break;
    }
    outbox_.send(frame, length);
}

[[gnu::noinline]] void DeviceApplication::sendCommandAck(uint16_t command, uint8_t result, uint8_t system,
                                                         uint8_t component) {
    uint8_t frame[kTelemetryFrameLength];
    outbox_.send(frame, outbox_.frames().commandAck(command, result, system, component, frame, sizeof frame));
}

[[gnu::noinline]] void DeviceApplication::sendTimesync(int64_t nowNs, int64_t theirs) {
    uint8_t frame[kTelemetryFrameLength];
    outbox_.send(frame, outbox_.frames().timesync(nowNs, theirs, frame, sizeof frame));
}

void DeviceApplication::handleIncoming() {
    // Small: it stays on the stack under every handler (the ATmega328P's deepest path).
    uint8_t buffer[32];
    for (int rounds = 0; rounds < 32; ++rounds) {  // bounded: the loop must keep its rate
        const size_t n = outbox_.link().read(buffer, sizeof buffer);
        if (n == 0) break;
        for (size_t i = 0; i < n; ++i) {
            // Handled where the receiver assembled it (no copy on the stack): it stays intact
            // until the next byte is parsed.
            ReceivedFrame frame;
            if (receiver_.parse(buffer[i], frame)) handleMessage(frame);
        }
    }
}

// Out of line: the version's message is off the stack before the text's (below) is built.
// Only capabilities (the payload's bytes 0-7) and flight_sw_version (16-19) are not zero, and
// MAVLink 2 sends no trailing zeros: so only the first 20 bytes are built, where the frame holds
// them (packFrame finds them in place), not the 78-byte struct and a frame for all of it.
[[gnu::noinline]] void DeviceApplication::sendAutopilotVersion() {
    constexpr size_t kCapabilities = offsetof(mavlink_autopilot_version_t, capabilities);
    constexpr size_t kVersion = offsetof(mavlink_autopilot_version_t, flight_sw_version);
    constexpr size_t kBuilt = kVersion + sizeof(uint32_t);
    static_assert(kCapabilities + sizeof(uint64_t) <= kVersion, "capabilities, then flight_sw_version");
    static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the fields' bytes in the wire's order");
    uint8_t frame[frameLength(kBuilt)];
    uint8_t* const payload = frame + kFrameHeaderLength;
    std::memset(payload, 0, kBuilt);
    // MAVLink 2, COMMAND_INT, integer parameters bytewise in the float field (parameter_table.hpp).
    const uint64_t capabilities = MAV_PROTOCOL_CAPABILITY_MAVLINK2 | MAV_PROTOCOL_CAPABILITY_COMMAND_INT |
                                  MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE;
    const uint32_t version = kFlightSoftwareVersion;
    std::memcpy(payload + kCapabilities, &capabilities, sizeof capabilities);  // little-endian, as the wire
    std::memcpy(payload + kVersion, &version, sizeof version);
    outbox_.send(frame, outbox_.frames().pack(frame, sizeof frame, SD_MESSAGE(AUTOPILOT_VERSION), payload, kBuilt));
}

[[gnu::noinline]] void DeviceApplication::sendProtocolVersion() {
    uint8_t frame[kTelemetryFrameLength];
    outbox_.send(frame, outbox_.frames().protocolVersion(frame, sizeof frame));
}

[[gnu::noinline]] void DeviceApplication::sendMessageInterval(uint32_t messageId) {
    uint8_t frame[kTelemetryFrameLength];
    outbox_.send(frame, outbox_.frames().messageInterval(uint16_t(messageId), int32_t(messageIntervalUs(messageId)), frame,
                                                sizeof frame));
}

[[gnu::noinline]] void DeviceApplication::sendFileTransferNak(const uint8_t* request, uint8_t system, uint8_t component) {
    uint8_t frame[kTelemetryFrameLength];
    outbox_.send(frame, outbox_.frames().fileTransferNak(system, component, request, frame, sizeof frame));
}

void DeviceApplication::handleFileTransfer(const ReceivedFrame& message) {
    // FILE_TRANSFER_PROTOCOL: target_network, target_system, target_component, then the FTP payload,
    // whose 12-byte header is all a NAK needs. MAVLink 2 drops trailing zero bytes: read them as 0.
    uint8_t header[15] = {};
    std::memcpy(header, message.payload, message.length < sizeof header ? message.length : sizeof header);
    if (!outbox_.addressedToUs(header[1])) return;
    if (header[3 + 3] >= 128) return;  // opcode: an ACK or a NAK is an answer, not a request
    sendFileTransferNak(header + 3, message.systemId, message.componentId);
}

// A command's answer goes after its COMMAND_ACK, as the command protocol has it ("ACK the command,
// then emit the message"): handleCommand notes it, sendReply sends it.
void DeviceApplication::sendReply() {
    const DeviceAction reply = state_.reply;
    state_.reply = DeviceAction::None;
    switch (reply) {
        case DeviceAction::SendVersion: sendVersion(); break;
        case DeviceAction::SendProtocolVersion:
            if (DeviceExtras::kProtocolVersion) sendProtocolVersion();
            break;
        case DeviceAction::SendMessageInterval:
            if (DeviceExtras::kMessageIntervalReply) sendMessageInterval(state_.replyMessageId.get());
            break;
        default: break;
    }
}

void DeviceApplication::sendVersion() {
    sendAutopilotVersion();
    StatusText text;
    versionText(text, config_.boardName, config_.imuName);
    outbox_.statusText(MAV_SEVERITY_INFO, text);
}

// Out of line: the defaults are built in a DeviceSettings temporary (~370 bytes on the AVR), which
// inlined into handleCommand sat on the stack under every command it handles — a save's STATUSTEXT
// was the Uno's deepest path (754 bytes measured in simavr, 400 of them handleCommand's frame).
[[gnu::noinline]] void DeviceApplication::resetSettings() {
    const uint8_t previousEstimator = settings_.estimator;
    // Made in place (the returned prvalue initialises settings_ anew: DeviceSettings is trivially
    // destructible and holds no const or reference member), not assigned from a 326-byte temporary
    // on this path's stack and copied.
    static_assert(std::is_trivially_destructible<DeviceSettings>::value, "settings_ is made anew without a destructor");
    ::new (&settings_) DeviceSettings(defaultSettings(config_.defaults));
    applySettings(previousEstimator, StreamSchedule::kAll);
    outbox_.statusText(MAV_SEVERITY_INFO, SD_TEXT("settings reset to defaults (not yet saved)"));
}

uint8_t DeviceApplication::setMessageIntervalCommand(float messageId, float intervalUs) {
    // µs; −1 off; 0 back to the stored rate (SR_*); at or below the sample period: every estimator step.
    const int stream = StreamSchedule::find(uint32_t(messageId));
    if (stream < 0) return MAV_RESULT_DENIED;
    // One conversion: of the stored rate for 0, else of the interval asked for. `intervalUs == 0.0f`
    // as its bits (+0 or −0), an integer test, not a libgcc float comparison.
    uint32_t bits;
    std::memcpy(&bits, &intervalUs, sizeof bits);
    const bool storedRate = (bits << 1) == 0;
    int32_t us = StreamSchedule::intervalOf(storedRate ? settings_.streamIntervalUs[stream] : intervalUs);
    if (!storedRate && us > 0 && float(us) <= 1e6f / settings_.sampleRateHz) us = StreamSchedule::kEveryStep;
    streams_.setInterval(StreamId(stream), us);  // in range already: −1, 0 or up to 2^31 − 1
    return MAV_RESULT_ACCEPTED;
}

uint8_t DeviceApplication::handleCommand(uint16_t command, float param1, float param2) {
    if (command == MAV_CMD_SET_MESSAGE_INTERVAL) return setMessageIntervalCommand(param1, param2);
    const DeviceCommand wanted = deviceCommand(command, param1);
    switch (wanted.action) {
        case DeviceAction::None:
            return wanted.result;
        case DeviceAction::LoadSettings: {
            const uint8_t previousEstimator = settings_.estimator;
            const SettingsLoad result = loadSettings(storage_, settings_);
            reportSettingsLoad(result == SettingsLoad::Loaded ? MAV_SEVERITY_INFO : MAV_SEVERITY_WARNING, result);
            applySettings(previousEstimator, StreamSchedule::kAll);
            return result == SettingsLoad::Loaded ? MAV_RESULT_ACCEPTED : MAV_RESULT_FAILED;
        }
        case DeviceAction::SaveSettings: {
            signing_.keepTimestamp(settings_);
            const bool ok = saveSettings(storage_, settings_);
            outbox_.statusText(ok ? MAV_SEVERITY_INFO : MAV_SEVERITY_ERROR, ok ? SD_TEXT("settings saved") : SD_TEXT("settings NOT saved: no storage"));
            return ok ? MAV_RESULT_ACCEPTED : MAV_RESULT_FAILED;
        }
        case DeviceAction::ResetSettings:
            resetSettings();
            return MAV_RESULT_ACCEPTED;
        case DeviceAction::CalibrateGyroscope:
            gyroCalibration_.start();
            outbox_.statusText(MAV_SEVERITY_INFO, SD_TEXT("gyro calibration: keep the board still for 2 s"));
            return MAV_RESULT_ACCEPTED;
        case DeviceAction::CalibrateGyroscopeTemperature: {
            if (!InUseCalibration::kThermalCapture) {
                outbox_.statusText(MAV_SEVERITY_WARNING, SD_TEXT("gyro-temp: not on this board"));
                return MAV_RESULT_UNSUPPORTED;
            }
            if (!inUse_.thermalCapturing()) {
                inUse_.startThermalCapture();
                outbox_.statusText(MAV_SEVERITY_INFO, SD_TEXT("gyro-temp: capture started, keep still while warming"));
                return MAV_RESULT_ACCEPTED;
            }
            const ThermalFitResult fit = inUse_.finishThermalCapture(settings_.inUse);
            outbox_.statusText(fit == ThermalFitResult::Ok ? MAV_SEVERITY_INFO : MAV_SEVERITY_WARNING, describe(fit));
            return fit == ThermalFitResult::Ok ? MAV_RESULT_ACCEPTED : MAV_RESULT_FAILED;
        }
        case DeviceAction::SendVersion:
        case DeviceAction::SendProtocolVersion:
        case DeviceAction::SendMessageInterval:  // 0 ("not available") for a message the board does not send
            state_.reply = wanted.action;
            state_.replyMessageId.set(uint32_t(param1));
            return MAV_RESULT_ACCEPTED;
        case DeviceAction::SendStream: {
            const int stream = StreamSchedule::find(uint32_t(param1));
            if (stream < 0) return MAV_RESULT_UNSUPPORTED;  // a message this board does not have
            streams_.request(StreamId(stream));               // the next pass sends it, with the newest sample
            return MAV_RESULT_ACCEPTED;
        }
        case DeviceAction::ResetEstimator:
            estimators_.reset();
            outbox_.statusText(MAV_SEVERITY_INFO, SD_TEXT("estimator reset"));
            return MAV_RESULT_ACCEPTED;
        case DeviceAction::Reboot:
            state_.rebootRequested = true;
            return MAV_RESULT_ACCEPTED;
    }
    return MAV_RESULT_UNSUPPORTED;
}

[[gnu::noinline]] void DeviceApplication::handleMessage(const ReceivedFrame& message) {
    if (ParameterProtocol::handles(message.messageId)) {
        const uint8_t previousEstimator = settings_.estimator;
        const int changed = parameters_.handle(message, settings_, wired());
        if (changed >= 0) applySettings(previousEstimator, streamOfParameter(size_t(changed)));
        return;
    }
    // Every message handled here has an id below 2^16: 16-bit comparisons (on the AVR, half the code).
    if (message.messageId > 0xFFFFu) return;
    switch (uint16_t(message.messageId)) {
        case MAVLINK_MSG_ID_COMMAND_LONG:
        case MAVLINK_MSG_ID_COMMAND_INT: {  // the same commands; none of them uses COMMAND_INT's x, y, z (positions)
            // What is read of either sits at the same offsets in both (asserted): one decode.
            static_assert(offsetof(mavlink_command_long_t, param1) == offsetof(mavlink_command_int_t, param1) &&
                              offsetof(mavlink_command_long_t, param2) == offsetof(mavlink_command_int_t, param2) &&
                              offsetof(mavlink_command_long_t, command) == offsetof(mavlink_command_int_t, command) &&
                              offsetof(mavlink_command_long_t, target_system) == offsetof(mavlink_command_int_t, target_system),
                          "COMMAND_LONG and COMMAND_INT hold param1, param2, command and target_system alike");
            mavlink_command_long_t request;
            decode(message, request);  // a COMMAND_INT's fields beyond param2 (x, y, z, frame, ...) are not read
            if (!outbox_.addressedToUs(request.target_system)) return;
            const uint16_t command = request.command;
            sendCommandAck(command, handleCommand(command, request.param1, request.param2), message.systemId,
                           message.componentId);
            sendReply();
            break;
        }
        case MAVLINK_MSG_ID_FILE_TRANSFER_PROTOCOL:
            if (DeviceExtras::kFileTransferNak) handleFileTransfer(message);
            break;
        case MAVLINK_MSG_ID_SETUP_SIGNING:
            handleSetupSigning(message);
            break;
        case MAVLINK_MSG_ID_TIMESYNC: {
            if (!DeviceExtras::kTimesync) break;
            mavlink_timesync_t sync;
            decode(message, sync);
            if (sync.tc1 == 0) {  // a request: answer with our clock, echoing theirs
                const int64_t nowNs = int64_t(clock_.microseconds()) * 1000;
                sendTimesync(nowNs, sync.ts1);
            }
            break;
        }
        default:
            break;
    }
}

}  // namespace strapdown
