// Shared helpers of the core tests: synthetic sensor readings for a known attitude.
#pragma once

#include <Eigen/Eigenvalues>
#include <random>

#include "core/quaternion.hpp"

namespace strapdown_test {

using Vec3 = strapdown::Vector3T<double>;
using Vec4 = strapdown::Vector4T<double>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kGravity = 9.80665;

// Earth field in ENU: 20 µT north, 45 µT down (a mid-latitude northern field, dip ≈ 66°).
inline Vec3 earthField() { return Vec3(0.0, 20.0, -45.0); }

// What a still sensor with attitude q_EB reads: specific force (up) and field, in the body frame.
inline Vec3 bodyAccelerometer(const Vec4& q) {
    return strapdown::quat::toRotationMatrix<double>(q).transpose() * Vec3(0.0, 0.0, kGravity);
}
inline Vec3 bodyMagnetometer(const Vec4& q) {
    return strapdown::quat::toRotationMatrix<double>(q).transpose() * earthField();
}

// Rotation angle between two attitudes, rad (q and −q are the same attitude).
inline double attitudeError(const Vec4& a, const Vec4& b) {
    return strapdown::quat::angle<double>(strapdown::quat::multiply<double>(a, strapdown::quat::conjugate<double>(b)));
}

// Deterministic Gaussian noise for the tests.
struct Noise {
    explicit Noise(unsigned seed = 12345) : rng(seed) {}
    std::mt19937 rng;
    std::normal_distribution<double> n{0.0, 1.0};
    Vec3 vec(double sigma) { return Vec3(n(rng), n(rng), n(rng)) * sigma; }
};

// Smallest eigenvalue of a (float or double) covariance, computed in double.
template <typename M> double smallestEigenvalue(const M& p) {
    using MatrixD = Eigen::Matrix<double, M::RowsAtCompileTime, M::ColsAtCompileTime>;
    Eigen::SelfAdjointEigenSolver<MatrixD> solver(MatrixD(p.template cast<double>()));
    return solver.eigenvalues().minCoeff();
}

}  // namespace strapdown_test
