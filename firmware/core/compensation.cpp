#include "core/compensation.hpp"

#include "core/sample_checks.hpp"

#include <cmath>
#include <cstring>

namespace strapdown {
namespace {

void setDiagonal(float m[9], float d) {
    for (int i = 0; i < 9; ++i) m[i] = (i % 4 == 0) ? d : 0.0f;
}

// The calibration's entries that are exactly 0 or 1 (an uncalibrated board's identity and diagonal
// models, makeAccelerometerCalibration & co.; a diagonal M_FS, f_gyro; a zero bias): told by their
// bits, since a float comparison is a library call on the AVR.
bool isZero(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return (bits & 0x7FFFFFFFu) == 0;  // +0 or −0
}

bool isOne(float value) {
    uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return bits == 0x3F800000u;
}

// m v, m row-major: each row m_i0 v_0 + (m_i1 v_1 + m_i2 v_2), the order in which Eigen sums a
// 3×3 product's row (its unrolled reduction halves the row), with the products by an exact 0
// (and their sums) left out and those by an exact 1 taken as they are: x·0 = 0, x + 0 = x and
// x·1 = x in floating point, so the result is the full product's (but for the sign of a zero,
// which no comparison sees). With floats in software (AVR, rv32) this is the lever: an
// uncalibrated board's eq. 1 is 3 multiplications instead of 18 and 12 additions, eqs. 2 and 4 3
// instead of 9 and 6 each (~6,000 cycles a sample on the Mega).
template <typename Scalar> Vector3T<Scalar> product(const float m[9], const Vector3T<Scalar>& v) {
    Vector3T<Scalar> out;
    for (int row = 0; row < 3; ++row) {
        Scalar term[3];
        bool zero[3];
        for (int col = 0; col < 3; ++col) {
            const float entry = m[3 * row + col];
            zero[col] = isZero(entry);
            term[col] = zero[col] ? Scalar(0) : isOne(entry) ? v(col) : Scalar(entry) * v(col);
        }
        const Scalar tail = zero[1] ? term[2] : zero[2] ? term[1] : term[1] + term[2];
        out(row) = zero[0] ? tail : (zero[1] && zero[2]) ? term[0] : term[0] + tail;
    }
    return out;
}

// raw − b, a zero bias's subtraction left out (x − 0 = x).
template <typename Scalar> Vector3T<Scalar> minusBias(const Vector3T<Scalar>& raw, const float b[3]) {
    Vector3T<Scalar> out;
    for (int i = 0; i < 3; ++i) out(i) = isZero(b[i]) ? raw(i) : raw(i) - Scalar(b[i]);
    return out;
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
    return product<Scalar>(c.misalignment, product<Scalar>(c.scale, minusBias<Scalar>(raw, c.bias)));
}

template <typename Scalar>
Vector3T<Scalar> compensateMagnetometer(const MagnetometerCalibration& c, const Vector3T<Scalar>& raw) {
    // Eq. 2.
    return product<Scalar>(c.softIronInverse, minusBias<Scalar>(raw, c.bias));
}

template <typename Scalar>
Vector3T<Scalar> compensateGyroscope(const GyroscopeCalibration& c, const Vector3T<Scalar>& raw) {
    // Eq. 4.
    return product<Scalar>(c.scale, minusBias<Scalar>(raw, c.bias));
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

// The axes in loops over an array: the same checks and sums in the same order, one copy of each
// (AVR: 330 -> 274 bytes of flash).
bool GyroBiasEstimator::addSample(float x, float y, float z) {
    // Finite by the exponent's bits (sample_checks.hpp), not std::isfinite's software comparisons
    // (AVR: an unordered test and a comparison with the largest float per value): the same answer.
    const float sample[3] = {x, y, z};
    for (int i = 0; i < 3; ++i)
        if (!isFiniteValue(sample[i])) return false;
    for (int i = 0; i < 3; ++i) sum_[i] += sample[i];
    ++count_;
    return true;
}

bool GyroBiasEstimator::bias(float out[3], uint32_t minimumSamples) const {
    if (count_ == 0 || count_ < minimumSamples) return false;
    for (int i = 0; i < 3; ++i) out[i] = static_cast<float>(sum_[i] / static_cast<double>(count_));
    return true;
}

}  // namespace strapdown
