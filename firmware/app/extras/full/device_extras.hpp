// What the device answers beyond the set every board keeps (README "Arduino AVR": HEARTBEAT,
// SYS_STATUS, ATTITUDE_QUATERNION, ATTITUDE, HIGHRES_IMU, RAW_IMU, STRAPDOWN_ESTIMATOR_STATUS,
// STATUSTEXT, the parameter protocol, SET_MESSAGE_INTERVAL, REQUEST_MESSAGE of the streams and of
// AUTOPILOT_VERSION, storage, gyro calibration, reboot): here all of it, as on every board but the
// ATmega328P's (../minimal/device_extras.hpp). Chosen per build by this folder on the include path
// (firmware/app/extras/<full|minimal>), as the estimators and the signing are; what a build leaves
// out costs it nothing, --gc-sections drops it.
#pragma once

namespace strapdown {

struct DeviceExtras {
    // TIMESYNC answered (the host's latency readout; MAVProxy's and QGroundControl's link timing).
    static constexpr bool kTimesync = true;
    // PROTOCOL_VERSION (MAV_CMD_REQUEST_PROTOCOL_VERSION, REQUEST_MESSAGE of it): MAVLink 2 only.
    static constexpr bool kProtocolVersion = true;
    // MAV_CMD_GET_MESSAGE_INTERVAL answered with MESSAGE_INTERVAL.
    static constexpr bool kMessageIntervalReply = true;
    // MAVLink FTP refused with its NAK at once (no file server), so that a client falls back at once.
    static constexpr bool kFileTransferNak = true;
    // The SCALED_IMU stream (SR_SCALED_IMU): the raw counts at the nominal scale.
    static constexpr bool kScaledImu = true;
};

}  // namespace strapdown
