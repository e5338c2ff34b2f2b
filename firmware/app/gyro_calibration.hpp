// The gyroscope bias measured on the device (seed eq. 3): the mean of two seconds of raw
// gyroscope counts, kept only if the board stayed still all along (rest detection on the
// compensated samples, core/rest_bias_estimator.hpp). At start-up and on
// MAV_CMD_PREFLIGHT_CALIBRATION; the application stores the result in the calibration.
#pragma once

#include <cstdint>

#include "core/compensation.hpp"
#include "core/rest_bias_estimator.hpp"
#include "ports/imu.hpp"

namespace strapdown {

enum class GyroCalibrationStep : uint8_t {
    Running,   // the window is not over
    Moved,     // over, but the board moved: no bias
    Measured,  // over: `bias` holds the mean, in counts
    NoSamples  // over without a usable sample
};

class GyroCalibration {
public:
    static constexpr uint32_t kWindowUs = 2000000;

    void start();
    bool running() const { return running_; }
    // One sample: its raw counts for the mean, its compensated rates and forces for the rest
    // detection, `dt` [s] since the previous one.
    GyroCalibrationStep step(const RawImuSample& raw, const Vector3T<float>& gyroscope,
                             const Vector3T<float>& accelerometer, float dt, float bias[3]);

private:
    bool running_ = false;
    // Set by the first sample: the low 32 bits of its time, compared by difference (exact across
    // their wrap, every 71.6 minutes). No initialiser: start() clears it, and step() runs only
    // after a start().
    uint32_t startUs_;
    GyroBiasEstimator mean_;
    RestDetectorT<float> stillness_;  // the detection only: the bias is the counts' mean above
};

}  // namespace strapdown
