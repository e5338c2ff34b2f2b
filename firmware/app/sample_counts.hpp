// A sensor's raw counts (RawImuSample, ports/imu.hpp) as the float vector the compensation and the
// gyroscope's calibration take.
#pragma once

#include <cstdint>

#include "core/quaternion.hpp"

namespace strapdown {

// Out of line, one copy for every sensor and every user (the compensation, the gyroscope's boot
// calibration): on the AVR each int16 → float conversion is a libgcc call with its registers loaded.
[[gnu::noinline]] inline Vector3T<float> countsOf(const int16_t counts[3]) {
    // A loop, one conversion call: three written out were three calls with their argument moves.
    Vector3T<float> v;
    float* const out = v.data();
    for (uint8_t i = 0; i < 3; ++i) out[i] = float(counts[i]);
    return v;
}

}  // namespace strapdown
