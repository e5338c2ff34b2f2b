// The device application, the same on every board and on the virtual board:
//   sample the IMU → compensate (seed eqs. 1-4) → estimate (MEKF or AQUA-KF, those the build
//   carries: estimator_bank.hpp) → publish MAVLink,
// and answer the host: SET/GET_MESSAGE_INTERVAL for stream rates, TIMESYNC for latency, the
// parameter protocol (PARAM_REQUEST_LIST/READ, PARAM_SET validated, PARAM_VALUE) for every setting,
// MAV_CMD_PREFLIGHT_STORAGE / MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN to keep them and restart, and what
// ground stations ask when a vehicle appears (REQUEST_MESSAGE, PROTOCOL_VERSION, COMMAND_INT, MAVLink
// FTP refused with its NAK): MAVProxy, MAVSDK and QGroundControl take the board as it comes. What
// a build answers beyond the set every board keeps (TIMESYNC, PROTOCOL_VERSION, MESSAGE_INTERVAL,
// the FTP NAK, SCALED_IMU) is its firmware/app/extras/<full|minimal>/device_extras.hpp: the
// ATmega328P's leaves them out (minimal/left_out.txt).
// It composes the parts that do each: the parameter protocols (parameter_protocol.hpp), message
// signing (message_signing.hpp), the gyroscope calibration (gyro_calibration.hpp), the stream
// schedule (stream_schedule.hpp), the commands (device_commands.hpp) and the outbox every frame
// leaves through (outbox.hpp).
// Portable: no board header, no heap; the board comes in through the interfaces of firmware/ports/.
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/device_commands.hpp"
#include "app/device_settings.hpp"
#include "app/gyro_calibration.hpp"
#include "in_use_calibration.hpp"  // this build's: firmware/app/in_use/<full|none>/, on the include path
#include "device_extras.hpp"  // this build's: firmware/app/extras/<full|minimal>/, on the include path
#include "device_signing.hpp"
#include "frame_receiver.hpp"  // this build's receiver, beside its signing (firmware/app/signing/<mavlink|none>/)  // this build's signing: firmware/app/signing/<mavlink|none>/, on the include path
#include "app/outbox.hpp"
#include "app/parameter_protocol.hpp"
#include "read_only_data.hpp"  // ReadOnlyText: firmware/app/read_only/<ram|flash>/, on the include path
#include "app/settings_store.hpp"
#include "app/stream_schedule.hpp"
#include "core/compensation.hpp"
#include "estimator_bank.hpp"  // the estimators of this build: firmware/app/estimators/<choice>/, on the include path
#include "ports/clock.hpp"
#include "ports/imu.hpp"
#include "ports/link.hpp"
#include "ports/storage.hpp"
#include "protocol/telemetry_frames.hpp"

namespace strapdown {

// The settings whose defaults a board chooses (the rest are DeviceSettings' own). Only these, not
// a whole DeviceSettings: the application keeps its configuration for MAV_CMD_PREFLIGHT_STORAGE's
// reset and SCALED_IMU's nominal scale, and a second DeviceSettings (~450 bytes) would not fit
// the ATmega328P's RAM.
struct BoardDefaults {
    uint8_t estimator = kDefaultEstimator;
    float sampleRateHz = kDefaultSampleRateHz;
    uint32_t serialBaud = kDefaultSerialBaud;
    // The nominal sensitivities of the IMU's ranges: the calibration's defaults are
    // makeAccelerometerCalibration(accelerometerSensitivity) and the others (compensation.hpp), and
    // SCALED_IMU is the raw counts times them. (m/s²)/count, (rad/s)/count, µT/count.
    float accelerometerSensitivity = 0.0f;
    float gyroscopeSensitivity = 0.0f;
    float magnetometerSensitivity = 0.0f;
};

// DeviceSettings() with a board's defaults.
DeviceSettings defaultSettings(const BoardDefaults& defaults);

// What of the DeviceConfig the application reads after construction (the ids and the channel
// are the outbox's, the radio links the parameter protocol's): kept as one block, copied whole
// (on the AVR one copy loop, not a load and a store per byte of each member).
struct KeptDeviceConfig {
    KeptDeviceConfig();  // out of line, as DeviceSettings' (device_settings.hpp)

    float nominalSamplePeriod = 0.005f;  // s: Δt of the first sample
    bool linkIsUsbSerial = false;  // only a wired link may set the signing key
    // Reported with the version (AUTOPILOT_VERSION, STATUSTEXT): texts in read-only data (SD_TEXT),
    // in flash on the AVR, where literals would be copied to RAM. Defaults, set by the constructor
    // (avr-gcc's PSTR is not allowed in a member initialiser): "virtual board", "simulated IMU".
    const ReadOnlyText* boardName;
    const ReadOnlyText* imuName;  // what the driver found
    // The board's defaults, before storage: the platform fills the calibration with the nominal
    // sensitivities of its IMU's ranges.
    BoardDefaults defaults;
};

struct DeviceConfig : KeptDeviceConfig {
    uint8_t systemId = 1;
    uint8_t componentId = 1;
    uint8_t channel = 0;  // MAVLink channel of the link
    // The links LNK_RADIO may choose (radioLinkBit): the chip's radios (the ESP32-S3/C3 have no
    // Classic Bluetooth: firmware/platform/esp32/chip/), every link elsewhere.
    uint8_t radioLinks = kAllRadioLinks;
};

// A number a build keeps only with a feature (the signing, an extra's reply); without it, an
// empty byte that reads 0 (the ATmega328P's RAM: 3 bytes each).
// No initialiser: it lives in DeviceApplication's value-initialised block (zero).
template <bool kKept>
struct KeptNumber {
    uint32_t get() const { return value_; }
    void set(uint32_t value) { value_ = value; }
    void increment() { ++value_; }

private:
    uint32_t value_;
};
template <>
struct KeptNumber<false> {
    uint32_t get() const { return 0; }
    void set(uint32_t) {}
    void increment() {}
};

class DeviceApplication {
public:
    // `storage` may be null (no persistence). Stored settings, if valid, replace the defaults.
    DeviceApplication(Imu& imu, Link& link, const Clock& clock, const DeviceConfig& config, Storage* storage);
    DeviceApplication(const DeviceApplication&) = delete;  // MAVLink's channel status points into it
    DeviceApplication& operator=(const DeviceApplication&) = delete;

    // One pass of the main loop: handles what the host sent, processes a new IMU sample if there is
    // one and publishes what is due. Returns true when a sample was processed.
    bool step();

    // Stream control (what MAV_CMD_SET_MESSAGE_INTERVAL does): interval in µs, 0 = every estimator
    // step, negative = off. Returns false for a message id that is not a stream. Until the next
    // boot, as in MAVLink's message-interval protocol; the SR_* parameters are the stored rates.
    bool setMessageInterval(uint32_t messageId, int64_t intervalUs);
    // What MESSAGE_INTERVAL reports: µs (every step: the sample period), −1 off, 0 no such stream.
    int64_t messageIntervalUs(uint32_t messageId) const;

    const DeviceSettings& settings() const { return settings_; }
    SettingsLoad settingsLoad() const { return settingsLoad_; }
    bool rebootRequested() const { return state_.rebootRequested; }  // the platform restarts the application
    bool gyroCalibrating() const { return gyroCalibration_.running(); }

    uint32_t samplesProcessed() const { return state_.samples; }
    uint32_t bytesDropped() const { return outbox_.bytesDropped(); }  // the link refused them (congestion)
    // Unsigned, forged or replayed frames, and signing keys offered over a radio.
    uint32_t rejectedSignatures() const { return signing_.refusedFrames() + state_.refusedSigningSetups.get(); }
    bool signing() const { return DeviceSigning::enabled(settings_); }
    float lastExecutionTimeUs() const { return state_.lastExecutionTimeUs; }

private:
    void handleIncoming();
    void handleMessage(const ReceivedFrame& message);
    void processSample(const RawImuSample& raw);
    void finishGyroCalibration(GyroCalibrationStep result, const float bias[3]);
    void reportInUseCalibration(uint8_t events);
    // Times in the application's loop are the low 32 bits of the device clock (µs), compared by
    // their difference: they wrap every 71.6 minutes, harmlessly for intervals of seconds (and
    // 64-bit arithmetic is several hundred bytes of libgcc on the AVR).
    void publishDue(uint32_t nowUs, bool sampleStep);  // the streams that are due
    void publish(StreamId stream);                     // one stream's frame, now
    Vector3T<float> angularRate() const;  // rad/s, board frame, of the last sample: bias removed
    void warnWhileImuUnhealthy(uint32_t nowUs);       // a STATUSTEXT now and every 10 s while it is
    void reportSettingsLoad(uint8_t severity, SettingsLoad result);  // a STATUSTEXT of what a load found
    void sendCommandAck(uint16_t command, uint8_t result, uint8_t system, uint8_t component);
    void sendTimesync(int64_t nowNs, int64_t theirs);
    void sendVersion();  // AUTOPILOT_VERSION and a STATUSTEXT naming the firmware, board and IMU
    void sendAutopilotVersion();
    void sendProtocolVersion();
    void sendMessageInterval(uint32_t messageId);
    void sendReply();  // the message a command asked for (reply_), after its COMMAND_ACK
    void handleFileTransfer(const ReceivedFrame& message);  // MAVLink FTP: a NAK, no files here
    void sendFileTransferNak(const uint8_t* request, uint8_t system, uint8_t component);
    uint8_t handleCommand(uint16_t command, float param1, float param2);
    void resetSettings();  // MAV_CMD_PREFLIGHT_STORAGE's reset: the board's defaults, not yet saved
    uint8_t setMessageIntervalCommand(float messageId, float intervalUs);
    // `stream`: the one whose SR_* setting to apply (a PARAM_SET of it), StreamSchedule::kAll, or −1.
    void applySettings(uint8_t previousEstimator, int stream);
    void applySigning();
    void handleSetupSigning(const ReceivedFrame& message);
    bool wired() const { return config_.linkIsUsbSerial || outbox_.link().lastReadWasWired(); }

    Imu& imu_;
    const Clock& clock_;
    KeptDeviceConfig config_;  // the DeviceConfig's part read after construction
    Storage* storage_;
    DeviceSettings settings_;
    SettingsLoad settingsLoad_;
    Outbox outbox_;
    ParameterProtocol parameters_;
    DeviceSigning signing_;
    FrameReceiver receiver_;
    StreamSchedule streams_;
    GyroCalibration gyroCalibration_;
    InUseCalibration inUse_;  // gyroscope b(T), hard iron learnt in use (issue 18)
    EstimatorBank estimators_;
    // What starts at zero, false or none, in one block: value-initialised (state_()), it is one
    // loop that clears it, not a store per member (on the AVR, 4 bytes of code per byte cleared).
    // No initialiser of its own in here: one would be a second store after the clearing.
    struct ZeroAtStart {
        bool settingsReported;
        uint32_t imuWarnedUs;  // when the last "IMU not answering" STATUSTEXT went out
        bool imuWarned;        // one has gone out (they are 10 s apart at least)
        bool rebootRequested;
        EstimatorOutput lastOutput;  // of the sample lastRaw (its time), which took lastExecutionTimeUs
        RawImuSample lastRaw;
        Vector3T<float> lastAcc, lastGyr, lastMag;
        uint32_t samples;
        float lastExecutionTimeUs;
        bool haveSample;
        KeptNumber<DeviceSigning::kAvailable> refusedSigningSetups;  // only a build with signing refuses a key
        DeviceAction reply;  // DeviceAction::None, 0
        KeptNumber<DeviceExtras::kMessageIntervalReply> replyMessageId;  // of SendMessageInterval
    } state_;
};

}  // namespace strapdown
