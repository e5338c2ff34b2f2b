#include "app/gyro_calibration.hpp"

#include "app/sample_counts.hpp"

namespace strapdown {

// Out of line: the boot and MAV_CMD_PREFLIGHT_CALIBRATION start it, and inlined each was a copy.
[[gnu::noinline]] void GyroCalibration::start() {
    mean_.reset();
    stillness_.reset();
    running_ = true;
    startUs_ = 0;
}

GyroCalibrationStep GyroCalibration::step(const RawImuSample& raw, const Vector3T<float>& gyroscope,
                                          const Vector3T<float>& accelerometer, float dt, float bias[3]) {
    if (startUs_ == 0) startUs_ = uint32_t(raw.timeUsec);
    const Vector3T<float> counts = countsOf(raw.gyroscope);
    mean_.addSample(counts(0), counts(1), counts(2));
    stillness_.update(gyroscope, accelerometer, dt);
    if (uint32_t(raw.timeUsec) - startUs_ < kWindowUs) return GyroCalibrationStep::Running;
    running_ = false;
    // Still for (nearly) the whole window: the rest detector needs its minimum time to say so.
    if (!stillness_.atRest() || stillness_.restTime() < 1.5f) return GyroCalibrationStep::Moved;
    return mean_.bias(bias) ? GyroCalibrationStep::Measured : GyroCalibrationStep::NoSamples;
}

}  // namespace strapdown
