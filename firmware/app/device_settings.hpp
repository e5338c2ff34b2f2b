// Everything a user can set on the device, as one plain struct: it is what the parameter protocol
// reads and writes (parameter_table.hpp) and what storage keeps (settings_store.hpp).
#pragma once

#include <cstdint>

#include "core/aqua_kalman_filter.hpp"
#include "core/compensation.hpp"
#include "core/multiplicative_kalman_filter.hpp"

namespace strapdown {

struct DeviceSettings {
    uint8_t estimator = 0;  // STRAPDOWN_ESTIMATOR: 0 MEKF, 1 AQUA-KF
    MultiplicativeKalmanFilterParameters mekf;
    AquaKalmanFilterParameters aquaKf;
    SensorCalibration calibration{};
    // MAVLink 2 signing: set over USB serial only (SETUP_SIGNING), kept with the settings.
    uint8_t signingEnabled = 0;
    uint8_t signingKey[32] = {};
    uint64_t signingTimestamp = 0;  // 10 µs units since 2015-01-01, as MAVLink counts
};

}  // namespace strapdown
