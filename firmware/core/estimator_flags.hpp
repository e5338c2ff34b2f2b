// Per-update status flags shared by the attitude estimators. Each update() clears them and sets
// what happened in that step, so a host can see at a glance why a sample did not count.
#pragma once

#include <cstdint>

namespace strapdown {

enum EstimatorFlag : uint16_t {
    kFlagInitialized = 1u << 0,            // the state holds an attitude (set on every step after init)
    kFlagInitializedNow = 1u << 1,         // this step initialised the state from AQUA
    kFlagTimeStepRejected = 1u << 2,       // dt not finite, ≤ 0 or above the limit: no prediction
    kFlagGyroscopeRejected = 1u << 3,      // ω not finite or above the range: no prediction
    kFlagAccelerometerRejected = 1u << 4,  // a not finite, too short or too long: no correction
    kFlagMagnetometerRejected = 1u << 5,   // m not finite or out of range: 6D correction instead
    kFlagMagnetometerDegenerate = 1u << 6, // m (nearly) parallel to gravity: 6D correction instead
    kFlagMagnetometerAbsent = 1u << 7,     // 6D update (no magnetometer given)
    kFlagCorrectionSkipped = 1u << 8,      // innovation covariance not invertible: no correction
    kFlagNumericalReset = 1u << 9,         // state became non-finite and was re-initialised
    kFlagAtRest = 1u << 10,                // rest detected: the gyroscope bias is being measured
    kFlagMagnetometerDisturbed = 1u << 11, // field norm or dip beyond one deviation scale from the reference
                                           // (MEKF: or its heading innovation was gated)
    kFlagAccelerometerDisturbed = 1u << 12, // MEKF: tilt innovation beyond the gate, down-weighted
};

}  // namespace strapdown
