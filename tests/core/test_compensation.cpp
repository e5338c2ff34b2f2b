#include <doctest/doctest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>

#include "core/compensation.hpp"
#include "test_support.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {
using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
void store(const RowMajor3& m, float out[9]) {
    for (int i = 0; i < 9; ++i) out[i] = static_cast<float>(m.data()[i]);
}
}  // namespace

TEST_CASE("accelerometer: distort with known M_d, M_FS, b, compensation returns the truth (eq. 1)") {
    RowMajor3 misalignment;
    misalignment << 1.0, 0.012, -0.008,
                    0.0, 1.0, 0.015,
                    0.0, 0.0, 1.0;
    RowMajor3 scale = RowMajor3::Zero();
    scale.diagonal() << 9.80665 / 16384.0 * 1.02, 9.80665 / 16384.0 * 0.97, 9.80665 / 16384.0 * 1.01;
    const Vec3 bias(120.0, -340.0, 560.0);  // counts

    AccelerometerCalibration c{};
    store(misalignment, c.misalignment);
    store(scale, c.scale);
    for (int i = 0; i < 3; ++i) c.bias[i] = static_cast<float>(bias(i));

    const Eigen::Matrix3d forward = misalignment * scale;
    for (const Vec3& truth : {Vec3(0, 0, 9.80665), Vec3(9.80665, 0, 0), Vec3(-3.0, 4.0, -8.2)}) {
        const Vec3 raw = forward.inverse() * truth + bias;
        const Vec3 compensated = compensateAccelerometer<double>(c, raw);
        CHECK((compensated - truth).norm() < 1e-5);  // float storage of the parameters
    }
}

TEST_CASE("magnetometer: hard and soft iron removed (eq. 2)") {
    RowMajor3 softIron;  // S: a symmetric ellipsoid, µT per count after inversion
    softIron << 1.3, 0.1, -0.05,
                0.1, 0.9, 0.02,
                -0.05, 0.02, 1.1;
    softIron /= 0.15;  // 0.15 µT per count nominal
    const Vec3 bias(35.0, -12.0, 80.0);
    MagnetometerCalibration c{};
    store(softIron.inverse(), c.softIronInverse);
    for (int i = 0; i < 3; ++i) c.bias[i] = static_cast<float>(bias(i));

    const Vec3 truth = earthField();
    const Vec3 raw = softIron * truth + bias;
    CHECK((compensateMagnetometer<double>(c, raw) - truth).norm() < 1e-4);
}

TEST_CASE("gyroscope: bias is the mean of stationary samples (eq. 3), then ω_c = f (ω_m − b) (eq. 4)") {
    GyroBiasEstimator estimator;
    float b[3] = {0, 0, 0};
    CHECK_FALSE(estimator.bias(b));  // nothing yet
    const double offsets[3] = {-21.0, 7.5, 3.25};
    for (int i = 0; i < 2000; ++i) {
        const double noise = ((i * 7919) % 101 - 50) / 25.0;  // deterministic zero-mean pattern
        CHECK(estimator.addSample(static_cast<float>(offsets[0] + noise), static_cast<float>(offsets[1] - noise),
                                  static_cast<float>(offsets[2] + 0.5 * noise)));
    }
    CHECK_FALSE(estimator.addSample(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f));
    CHECK(estimator.sampleCount() == 2000);
    CHECK_FALSE(estimator.bias(b, 5000));  // too few for the caller's minimum
    REQUIRE(estimator.bias(b, 1000));
    for (int i = 0; i < 3; ++i) CHECK(b[i] == doctest::Approx(offsets[i]).epsilon(1e-2));

    GyroscopeCalibration c = makeGyroscopeCalibration(static_cast<float>(kDeg / 131.0));  // ±250 °/s part
    for (int i = 0; i < 3; ++i) c.bias[i] = b[i];
    const Vec3 raw(131.0 + b[0], b[1], -262.0 + b[2]);
    const Vec3 omega = compensateGyroscope<double>(c, raw);
    CHECK(omega(0) == doctest::Approx(kDeg).epsilon(1e-5));
    CHECK(std::abs(omega(1)) < 1e-9);
    CHECK(omega(2) == doctest::Approx(-2 * kDeg).epsilon(1e-5));
}

TEST_CASE("the calibration record is plain data the firmware can copy byte for byte") {
    CHECK(std::is_trivially_copyable<SensorCalibration>::value);
    CHECK(std::is_standard_layout<SensorCalibration>::value);
    CHECK(sizeof(SensorCalibration) == sizeof(float) * (9 + 9 + 3 + 9 + 3 + 9 + 3));
}

// compensation.cpp leaves out the products by exact zeros and ones (and the sums and subtractions of
// zeros): the same values as the textbook products M_d (M_FS (a_m − b)), S⁻¹ (m_m − b) and
// f (ω_m − b) in Eigen, for full matrices and for matrices with zeros and ones anywhere.
TEST_CASE("eqs. 1, 2, 4: the products with exact zeros and ones left out equal the full products") {
    using Matrix3f = Eigen::Matrix<float, 3, 3, Eigen::RowMajor>;
    uint32_t state = 14;
    const auto uniform = [&state]() {  // a small LCG: the same cases on every platform
        state = state * 1664525u + 1013904223u;
        return static_cast<float>(state >> 8) / 16777216.0f * 2.0f - 1.0f;
    };
    const auto entry = [&]() {  // a third zeros, a sixth ones, the rest anything
        const float pick = uniform();
        return pick < -0.33f ? 0.0f : pick < 0.0f ? 1.0f : uniform() * 1.5f;
    };
    for (int trial = 0; trial < 2000; ++trial) {
        AccelerometerCalibration a{};
        MagnetometerCalibration m{};
        GyroscopeCalibration g{};
        const bool full = trial % 4 == 0;
        for (int i = 0; i < 9; ++i) {
            a.misalignment[i] = full ? uniform() : entry();
            a.scale[i] = full ? uniform() : entry();
            m.softIronInverse[i] = full ? uniform() : entry();
            g.scale[i] = full ? uniform() : entry();
        }
        for (int i = 0; i < 3; ++i) {
            a.bias[i] = trial % 3 == 0 ? 0.0f : 500.0f * uniform();
            m.bias[i] = trial % 3 == 1 ? 0.0f : 500.0f * uniform();
            g.bias[i] = trial % 3 == 2 ? 0.0f : 500.0f * uniform();
        }
        const Vector3T<float> raw(std::round(20000.0f * uniform()), std::round(20000.0f * uniform()),
                                  std::round(20000.0f * uniform()));
        const auto M = [](const float* v) { return Eigen::Map<const Matrix3f>(v); };
        const auto b = [](const float* v) { return Eigen::Map<const Eigen::Vector3f>(v); };
        const Eigen::Vector3f accTextbook = M(a.misalignment) * (M(a.scale) * (raw - b(a.bias)));
        const Eigen::Vector3f magTextbook = M(m.softIronInverse) * (raw - b(m.bias));
        const Eigen::Vector3f gyrTextbook = M(g.scale) * (raw - b(g.bias));
        const Vector3T<float> acc = compensateAccelerometer<float>(a, raw);
        const Vector3T<float> mag = compensateMagnetometer<float>(m, raw);
        const Vector3T<float> gyr = compensateGyroscope<float>(g, raw);
        // float rounding only: the sums may be associated differently from Eigen's (its order
        // differs between builds), each a few units in the last place of the terms' magnitude
        const float accScale = 1.0f + (M(a.misalignment).cwiseAbs() * (M(a.scale).cwiseAbs() * (raw - b(a.bias)).cwiseAbs())).maxCoeff();
        const float magScale = 1.0f + (M(m.softIronInverse).cwiseAbs() * (raw - b(m.bias)).cwiseAbs()).maxCoeff();
        const float gyrScale = 1.0f + (M(g.scale).cwiseAbs() * (raw - b(g.bias)).cwiseAbs()).maxCoeff();
        REQUIRE((acc - accTextbook).cwiseAbs().maxCoeff() <= 4e-7f * accScale);
        REQUIRE((mag - magTextbook).cwiseAbs().maxCoeff() <= 4e-7f * magScale);
        REQUIRE((gyr - gyrTextbook).cwiseAbs().maxCoeff() <= 4e-7f * gyrScale);
    }
}

TEST_CASE("eqs. 1, 2, 4 of an uncalibrated board (identity and diagonal models, zero bias): exactly the counts times the sensitivity") {
    const float accSensitivity = 9.80665f / 16384.0f, gyrSensitivity = 0.000133f, magSensitivity = 0.15f;
    const AccelerometerCalibration a = makeAccelerometerCalibration(accSensitivity);
    const MagnetometerCalibration m = makeMagnetometerCalibration(magSensitivity);
    const GyroscopeCalibration g = makeGyroscopeCalibration(gyrSensitivity);
    const Vector3T<float> raw(-16384.0f, 123.0f, 32767.0f);
    const Vector3T<float> acc = compensateAccelerometer<float>(a, raw), mag = compensateMagnetometer<float>(m, raw),
                          gyr = compensateGyroscope<float>(g, raw);
    for (int i = 0; i < 3; ++i) {
        CHECK(acc(i) == raw(i) * accSensitivity);
        CHECK(mag(i) == raw(i) * magSensitivity);
        CHECK(gyr(i) == raw(i) * gyrSensitivity);
    }
}
