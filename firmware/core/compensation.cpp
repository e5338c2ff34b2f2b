#include "core/compensation.hpp"

#include <cmath>

namespace strapdown {
namespace {

void setDiagonal(float m[9], float d) {
    for (int i = 0; i < 9; ++i) m[i] = (i % 4 == 0) ? d : 0.0f;
}

template <typename Scalar> Matrix3T<Scalar> matrixFrom(const float m[9]) {
    return Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(m).template cast<Scalar>();
}

template <typename Scalar> Vector3T<Scalar> vectorFrom(const float v[3]) {
    return Eigen::Map<const Eigen::Matrix<float, 3, 1>>(v).template cast<Scalar>();
}

}  // namespace

AccelerometerCalibration makeAccelerometerCalibration(float sensitivity) {
    AccelerometerCalibration c{};
    setDiagonal(c.misalignment, 1.0f);
    setDiagonal(c.scale, sensitivity);
    return c;
}

MagnetometerCalibration makeMagnetometerCalibration(float sensitivity) {
    MagnetometerCalibration c{};
    setDiagonal(c.softIronInverse, sensitivity);
    return c;
}

GyroscopeCalibration makeGyroscopeCalibration(float sensitivity) {
    GyroscopeCalibration c{};
    setDiagonal(c.scale, sensitivity);
    return c;
}

template <typename Scalar>
Vector3T<Scalar> compensateAccelerometer(const AccelerometerCalibration& c, const Vector3T<Scalar>& raw) {
    // Eq. 1.
    return matrixFrom<Scalar>(c.misalignment) * (matrixFrom<Scalar>(c.scale) * (raw - vectorFrom<Scalar>(c.bias)));
}

template <typename Scalar>
Vector3T<Scalar> compensateMagnetometer(const MagnetometerCalibration& c, const Vector3T<Scalar>& raw) {
    // Eq. 2.
    return matrixFrom<Scalar>(c.softIronInverse) * (raw - vectorFrom<Scalar>(c.bias));
}

template <typename Scalar>
Vector3T<Scalar> compensateGyroscope(const GyroscopeCalibration& c, const Vector3T<Scalar>& raw) {
    // Eq. 4.
    return matrixFrom<Scalar>(c.scale) * (raw - vectorFrom<Scalar>(c.bias));
}

template Vector3T<float> compensateAccelerometer<float>(const AccelerometerCalibration&, const Vector3T<float>&);
template Vector3T<double> compensateAccelerometer<double>(const AccelerometerCalibration&, const Vector3T<double>&);
template Vector3T<float> compensateMagnetometer<float>(const MagnetometerCalibration&, const Vector3T<float>&);
template Vector3T<double> compensateMagnetometer<double>(const MagnetometerCalibration&, const Vector3T<double>&);
template Vector3T<float> compensateGyroscope<float>(const GyroscopeCalibration&, const Vector3T<float>&);
template Vector3T<double> compensateGyroscope<double>(const GyroscopeCalibration&, const Vector3T<double>&);

void GyroBiasEstimator::reset() {
    sum_[0] = sum_[1] = sum_[2] = 0.0;
    count_ = 0;
}

bool GyroBiasEstimator::addSample(float x, float y, float z) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) return false;
    sum_[0] += x;
    sum_[1] += y;
    sum_[2] += z;
    ++count_;
    return true;
}

bool GyroBiasEstimator::bias(float out[3], uint32_t minimumSamples) const {
    if (count_ == 0 || count_ < minimumSamples) return false;
    for (int i = 0; i < 3; ++i) out[i] = static_cast<float>(sum_[i] / static_cast<double>(count_));
    return true;
}

}  // namespace strapdown
