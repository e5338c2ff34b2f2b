// A sensor's raw counts (RawImuSample, ports/imu.hpp) as the float vector the compensation and the
// gyroscope's calibration take.
#pragma once

#include <cstdint>

#include "core/quaternion.hpp"

namespace strapdown {

// Out of line, one copy for every sensor and every user (the compensation, the gyroscope's boot
// calibration): on the AVR each int16 → float conversion is a libgcc call with its registers loaded.
[[gnu::noinline]] inline Vector3T<float> countsOf(const int16_t counts[3]) {
    return Vector3T<float>(float(counts[0]), float(counts[1]), float(counts[2]));
}

}  // namespace strapdown
