// The ATmega328P's (Arduino Uno, Nano) set: its 32 KB of flash hold the MEKF, the calibration and
// the MAVLink a Strapdown host needs (`strapdown gui|record|calibrate|params --serial` unchanged:
// HEARTBEAT, SYS_STATUS, ATTITUDE_QUATERNION, ATTITUDE, HIGHRES_IMU, RAW_IMU for calibration,
// STRAPDOWN_ESTIMATOR_STATUS, STATUSTEXT, the parameter protocol, SET_MESSAGE_INTERVAL,
// REQUEST_MESSAGE, storage, reboot), and not what only stock ground stations' extras use. What it
// leaves out is listed once, in left_out.txt beside this file, which `strapdown flash` prints
// after flashing an Uno or a Nano and the README's "Arduino AVR" section names (a test holds the
// three together). See ../full/device_extras.hpp for what each switch is.
#pragma once

namespace strapdown {

struct DeviceExtras {
    // No answer: the host's latency reads "—"; pymavlink and MAVProxy need none.
    static constexpr bool kTimesync = false;
    // MAV_RESULT_UNSUPPORTED: a ground station takes MAVLink 2 from the frames themselves.
    static constexpr bool kProtocolVersion = false;
    // MAV_RESULT_UNSUPPORTED (SET_MESSAGE_INTERVAL, which the host uses, is kept).
    static constexpr bool kMessageIntervalReply = false;
    // No answer: MAVProxy falls back to PARAM_REQUEST_LIST after its FTP timeout instead of at once.
    static constexpr bool kFileTransferNak = false;
    // No such stream, nor its SR_SCALED_IMU parameter (StreamSchedule::published): calibration uses RAW_IMU.
    static constexpr bool kScaledImu = false;
};

}  // namespace strapdown
