// Sensor compensation: raw counts in, SI units out (seed eqs. 1-4).
//
//   accelerometer  a_c = M_d M_FS (a_m − b)        (eq. 1; Kuncar, Sysel & Urbanek 2016)
//   magnetometer   m_c = S⁻¹ (m_m − b)              (eq. 2; Amorim 2012; Kuncar et al. 2016)
//   gyroscope      b_gyro = mean of N stationary ω_m (eq. 3), ω_c = f_gyro (ω_m − b_gyro) (eq. 4)
//
// The parameters are a plain, trivially copyable struct of float arrays (row-major 3×3), so the
// firmware can store it byte for byte and the host can send it field by field as parameters.
// The nominal sensitivity of the sensor is part of the scale matrices: M_FS is in (m/s²)/count,
// S⁻¹ in µT/count and f_gyro in (rad/s)/count; biases are in counts.
#pragma once

#include <cstdint>

#include "core/quaternion.hpp"

namespace strapdown {

struct AccelerometerCalibration {
    float misalignment[9];  // M_d, row-major, dimensionless (identity when axes are orthogonal)
    float scale[9];         // M_FS, row-major, (m/s²)/count (diagonal in the seed's model)
    float bias[3];          // b, counts
};

struct MagnetometerCalibration {
    float softIronInverse[9];  // S⁻¹, row-major, µT/count (symmetric for an ellipsoid fit)
    float bias[3];             // b (hard iron), counts
};

struct GyroscopeCalibration {
    float scale[9];  // f_gyro, row-major, (rad/s)/count; the seed's scalar f_gyro on the diagonal
    float bias[3];   // b_gyro, counts
};

struct SensorCalibration {
    AccelerometerCalibration accelerometer;
    MagnetometerCalibration magnetometer;
    GyroscopeCalibration gyroscope;
};

// Identity models with the given nominal sensitivities (SI units per count) and zero bias.
AccelerometerCalibration makeAccelerometerCalibration(float sensitivity);
MagnetometerCalibration makeMagnetometerCalibration(float sensitivity);
GyroscopeCalibration makeGyroscopeCalibration(float sensitivity);

template <typename Scalar>
Vector3T<Scalar> compensateAccelerometer(const AccelerometerCalibration& c, const Vector3T<Scalar>& raw);
template <typename Scalar>
Vector3T<Scalar> compensateMagnetometer(const MagnetometerCalibration& c, const Vector3T<Scalar>& raw);
template <typename Scalar>
Vector3T<Scalar> compensateGyroscope(const GyroscopeCalibration& c, const Vector3T<Scalar>& raw);

// Eq. 3: gyroscope bias as the mean of N samples taken while the sensor is at rest. Accumulates
// in double where available (float on AVR, where double is float) so long windows keep precision.
class GyroBiasEstimator {
public:
    void reset();
    // Adds one raw sample (counts). Non-finite samples are refused (returns false, not counted).
    bool addSample(float x, float y, float z);
    uint32_t sampleCount() const { return count_; }
    // Mean of the samples so far, in counts. Returns false (and leaves `bias` alone) if fewer
    // than `minimumSamples` were added.
    bool bias(float bias[3], uint32_t minimumSamples = 1) const;

private:
    double sum_[3] = {0.0, 0.0, 0.0};
    uint32_t count_ = 0;
};

}  // namespace strapdown
