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
};

}  // namespace strapdown
