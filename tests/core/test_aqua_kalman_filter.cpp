#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <random>

#include "allocation_counter.hpp"
#include "core/aqua_kalman_filter.hpp"
#include "test_support.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {

using FilterD = AquaKalmanFilterT<double>;
using FilterF = AquaKalmanFilterT<float>;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

}  // namespace

TEST_CASE("initialises from the first valid AQUA solution") {
    FilterD f;
    CHECK_FALSE(f.initialized());
    const Vec4 truth = quat::fromEulerZYX<double>(0.3, -0.2, 2.0);
    uint16_t flags = f.update(Vec3::Zero(), Vec3(kNaN, 0, 0), bodyMagnetometer(truth), 0.01);
    CHECK_FALSE(f.initialized());
    CHECK((flags & kFlagAccelerometerRejected) != 0);
    flags = f.update(Vec3::Zero(), bodyAccelerometer(truth), bodyMagnetometer(truth), 0.01);
    CHECK(f.initialized());
    CHECK((flags & kFlagInitializedNow) != 0);
    CHECK(attitudeError(f.quaternion(), truth) < 1e-9);
}

TEST_CASE("prediction alone integrates a constant rate to the analytic quaternion") {
    FilterD f;
    const Vec4 q0 = quat::fromEulerZYX<double>(0.2, 0.1, -0.4);
    f.setQuaternion(q0);
    const Vec3 omega(0.3, -1.1, 0.7);  // rad/s, body frame
    const double dt = 0.005;
    const int steps = 2000;
    for (int i = 0; i < steps; ++i) {
        // No accelerometer: the correction is skipped, so this is pure eq. 5.
        const uint16_t flags = f.update(omega, Vec3(kNaN, kNaN, kNaN), dt);
        REQUIRE((flags & kFlagAccelerometerRejected) != 0);
    }
    const double t = steps * dt;
    const Vec4 analytic = quat::multiply<double>(q0, quat::fromAxisAngle<double>(omega.normalized(), omega.norm() * t));
    CHECK(attitudeError(f.quaternion(), analytic) < 1e-9);
}

// Worst error while tracking a constant-rate rotation from noise-free, consistent measurements.
double worstTrackingError(const AquaKalmanFilterParameters& parameters) {
    FilterD f(parameters);
    const Vec4 q0 = quat::fromEulerZYX<double>(-0.5, 0.3, 1.0);
    const Vec3 omega(0.8, 0.2, -0.5);
    const double dt = 1.0 / 285.7;
    double worst = 0;
    for (int i = 0; i <= 3000; ++i) {
        const Vec4 truth = quat::multiply<double>(q0, quat::fromRotationVector<double>(omega * (i * dt)));
        f.update(omega, bodyAccelerometer(truth), bodyMagnetometer(truth), dt);
        worst = std::max(worst, attitudeError(f.quaternion(), truth));
    }
    return worst;
}

TEST_CASE("a constant-rate rotation with consistent measurements is tracked exactly") {
    CHECK(worstTrackingError(AquaKalmanFilterParameters()) < 1e-6);
}

TEST_CASE("converges from a wrong start (9D) and levels from a wrong start (6D)") {
    Noise noise;
    const Vec4 truth = quat::fromEulerZYX<double>(0.4, -0.6, 2.2);
    const Vec4 wrong = quat::fromEulerZYX<double>(-0.3, 0.5, -1.0);  // ~150° away
    REQUIRE(attitudeError(wrong, truth) > 2.0);
    const double dt = 0.005;

    FilterD f9;
    f9.setQuaternion(wrong);
    double afterTenSeconds = 0;
    for (int i = 0; i < 16000; ++i) {  // 80 s
        f9.update(noise.vec(0.004), bodyAccelerometer(truth) + noise.vec(0.05), bodyMagnetometer(truth) + noise.vec(0.5), dt);
        if (i == 2000) afterTenSeconds = attitudeError(f9.quaternion(), truth);
    }
    CHECK(afterTenSeconds < 10.0 * kDeg);  // the bulk of 150° within 10 s
    CHECK(attitudeError(f9.quaternion(), truth) < 1.0 * kDeg);

    FilterD f6;
    f6.setQuaternion(wrong);
    for (int i = 0; i < 16000; ++i) f6.update(noise.vec(0.004), bodyAccelerometer(truth) + noise.vec(0.05), dt);
    const Vec3 upInBody = bodyAccelerometer(truth).normalized();
    const Vec3 upEstimated = quat::rotate<double>(f6.quaternion(), upInBody);
    CHECK(std::acos(std::min(1.0, upEstimated(2))) < 1.0 * kDeg);  // inclination correct
}

TEST_CASE("6D heading follows the gyroscope and is not pulled by the accelerometer") {
    FilterD f;
    const Vec4 start = quat::fromEulerZYX<double>(0.0, 0.0, 1.0);
    f.setQuaternion(start);
    const double dt = 0.005;
    // Static, level: heading must stay exactly where it started.
    for (int i = 0; i < 2000; ++i) f.update(Vec3::Zero(), bodyAccelerometer(start), dt);
    CHECK(quat::toEulerZYX<double>(f.quaternion())(2) == doctest::Approx(1.0).epsilon(1e-9));
    // Yaw at 0.5 rad/s for 2 s: heading advances by 1 rad.
    for (int i = 0; i < 400; ++i) f.update(Vec3(0, 0, 0.5), bodyAccelerometer(start), dt);
    CHECK(quat::toEulerZYX<double>(f.quaternion())(2) == doctest::Approx(2.0).epsilon(1e-6));
    CHECK((f.flags() & kFlagMagnetometerAbsent) != 0);
}

TEST_CASE("bad inputs never enter the state and are flagged") {
    FilterD f;
    const Vec4 truth = quat::fromEulerZYX<double>(0.1, 0.2, 0.3);
    const Vec3 acc = bodyAccelerometer(truth), mag = bodyMagnetometer(truth);
    f.update(Vec3::Zero(), acc, mag, 0.01);
    REQUIRE(f.initialized());
    const Vec4 before = f.quaternion();

    struct Case {
        Vec3 gyr, acc, mag;
        double dt;
        uint16_t expected;
    };
    const Case cases[] = {
        {Vec3(kNaN, 0, 0), acc, mag, 0.01, kFlagGyroscopeRejected},
        {Vec3(100, 0, 0), acc, mag, 0.01, kFlagGyroscopeRejected},  // 5700 °/s: out of range
        {Vec3(0.5, 0, 0), acc, mag, kNaN, kFlagTimeStepRejected},
        {Vec3(0.5, 0, 0), acc, mag, -0.01, kFlagTimeStepRejected},
        {Vec3(0.5, 0, 0), acc, mag, 0.0, kFlagTimeStepRejected},
        {Vec3(0.5, 0, 0), acc, mag, 30.0, kFlagTimeStepRejected},
    };
    for (const Case& c : cases) {
        const uint16_t flags = f.update(c.gyr, c.acc, c.mag, c.dt);
        CHECK((flags & c.expected) != 0);
        CHECK(attitudeError(f.quaternion(), before) < 1e-9);  // consistent measurement, no prediction
        CHECK(f.quaternion().allFinite());
    }
    // Bad accelerometer: no correction (the prediction with zero rate changes nothing).
    for (const Vec3& a : {Vec3(kNaN, 0, 9), Vec3(kInf, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 1e4)}) {
        const uint16_t flags = f.update(Vec3::Zero(), a, mag, 0.01);
        CHECK((flags & kFlagAccelerometerRejected) != 0);
        CHECK(attitudeError(f.quaternion(), before) < 1e-9);
    }
    // Bad magnetometer: a 6D step instead, flagged, heading kept.
    for (const Vec3& m : {Vec3(kNaN, 0, 0), Vec3(0, 0, 0), Vec3(1e5, 0, 0)}) {
        const uint16_t flags = f.update(Vec3::Zero(), acc, m, 0.01);
        CHECK((flags & kFlagMagnetometerRejected) != 0);
        CHECK(attitudeError(f.quaternion(), before) < 1e-9);
    }
    // A field parallel to gravity has no heading: flagged degenerate, 6D step.
    const uint16_t flags = f.update(Vec3::Zero(), acc, acc * 5.0, 0.01);
    CHECK((flags & kFlagMagnetometerDegenerate) != 0);
    CHECK(attitudeError(f.quaternion(), before) < 1e-9);
    CHECK(smallestEigenvalue(f.covariance()) > 0);
}

TEST_CASE("reset re-initialises from AQUA") {
    FilterD f;
    const Vec4 a = quat::fromEulerZYX<double>(0.1, 0.2, 0.3);
    const Vec4 b = quat::fromEulerZYX<double>(-1.0, 0.5, -2.0);
    f.update(Vec3::Zero(), bodyAccelerometer(a), bodyMagnetometer(a), 0.01);
    REQUIRE(attitudeError(f.quaternion(), a) < 1e-9);
    f.reset();
    CHECK_FALSE(f.initialized());
    const uint16_t flags = f.update(Vec3::Zero(), bodyAccelerometer(b), bodyMagnetometer(b), 0.01);
    CHECK((flags & kFlagInitializedNow) != 0);
    CHECK(attitudeError(f.quaternion(), b) < 1e-9);
}

TEST_CASE("10^7 noisy float steps keep |q| = 1 and P symmetric positive definite, with no allocation") {
    Noise noise;
    FilterF f;
    const double dt = 0.0035;
    Vec4 truth = quat::fromEulerZYX<double>(0.3, 0.2, 0.1);
    Vec3 omega(0.5, -0.3, 0.8);
    double worstNorm = 0, worstEigen = 1e30, worstAsymmetry = 0;
    strapdown_test::AllocationScope allocations;
    for (long i = 0; i < 10000000L; ++i) {
        if (i % 20000 == 0) omega = noise.vec(1.5);  // a new random rotation every 70 s
        truth = quat::multiply<double>(truth, quat::fromRotationVector<double>(omega * dt));
        const Vec3 gyr = omega + noise.vec(0.01);
        const Vec3 acc = bodyAccelerometer(truth) + noise.vec(0.3);
        const Vec3 mag = bodyMagnetometer(truth) + noise.vec(1.0);
        if (i % 2 == 0)
            f.update(gyr.cast<float>(), acc.cast<float>(), mag.cast<float>(), float(dt));
        else
            f.update(gyr.cast<float>(), acc.cast<float>(), float(dt));
        if (i % 100000 == 0) {
            truth.normalize();
            worstNorm = std::max(worstNorm, std::abs(double(f.quaternion().norm()) - 1.0));
            worstEigen = std::min(worstEigen, smallestEigenvalue(f.covariance()));
            worstAsymmetry = std::max(worstAsymmetry, double((f.covariance() - f.covariance().transpose()).norm()));
        }
    }
    CHECK(allocations.count() == 0);
    CHECK(worstNorm < 1e-6);
    CHECK(worstEigen > 0);
    CHECK(worstAsymmetry == 0);
    CHECK(attitudeError(f.quaternion().cast<double>(), truth.normalized()) < 5 * kDeg);
}

TEST_CASE("the allocation counter itself sees an allocation") {
    strapdown_test::AllocationScope allocations;
    int* volatile p = new int(3);  // volatile: the compiler may not elide the pair
    CHECK(allocations.count() == 1);
    delete p;
    void* volatile m = std::malloc(16);
    CHECK(allocations.count() == 2);
    std::free(m);
}

TEST_CASE("float and double instantiations of the same code agree") {
    Noise noise;
    FilterF ff;
    FilterD fd;
    Vec4 truth = quat::fromEulerZYX<double>(0.3, 0.2, 0.1);
    const Vec3 omega(0.4, 0.9, -0.2);
    const double dt = 0.0035;
    double worst = 0;
    for (int i = 0; i < 20000; ++i) {
        truth = quat::multiply<double>(truth, quat::fromRotationVector<double>(omega * dt));
        const Vec3 gyr = omega + noise.vec(0.01), acc = bodyAccelerometer(truth) + noise.vec(0.2),
                   mag = bodyMagnetometer(truth) + noise.vec(0.8);
        ff.update(gyr.cast<float>(), acc.cast<float>(), mag.cast<float>(), float(dt));
        fd.update(gyr, acc, mag, dt);
        worst = std::max(worst, attitudeError(ff.quaternion().cast<double>(), fd.quaternion()));
    }
    CHECK(worst < 0.01 * kDeg);
}

TEST_CASE("a constant gyroscope bias measured at rest no longer drifts the heading (6D)") {
    Noise noise;
    const Vec3 bias(0.0, 0.0, 0.00873);  // 0.5 °/s about z, as BROAD's IMU has
    const double dt = 0.005;
    const Vec4 start = quat::fromEulerZYX<double>(0.1, -0.1, 0.5);
    const Vec3 omega(0.0, 0.0, 0.3);
    double error[2];
    for (int withRest = 0; withRest < 2; ++withRest) {
        AquaKalmanFilterParameters p;
        p.restBiasEstimation = withRest == 1;
        FilterD f(p);
        f.update(Vec3::Zero(), bodyAccelerometer(start), dt);
        f.setQuaternion(start);
        for (int i = 0; i < 1000; ++i) f.update(bias + noise.vec(0.003), bodyAccelerometer(start) + noise.vec(0.05), dt);
        if (withRest) {
            CHECK(f.atRest());
            CHECK((f.gyroscopeBias() - bias).norm() < 5e-4);
        }
        Vec4 truth = start;  // then turn about the vertical for 20 s
        for (int i = 0; i < 4000; ++i) {
            truth = quat::multiply<double>(truth, quat::fromRotationVector<double>(omega * dt));
            f.update(omega + bias + noise.vec(0.003), bodyAccelerometer(truth) + noise.vec(0.05), dt);
        }
        error[withRest] = attitudeError(f.quaternion(), truth);
    }
    CHECK(error[0] > 10.0 * kDeg);  // 25 s at 0.5 °/s
    CHECK(error[1] < 1.0 * kDeg);
    CHECK(error[1] < error[0] / 10);
}

TEST_CASE("a magnet near the sensor never tilts the attitude, is flagged, and heading recovers") {
    Noise noise;
    FilterD f;
    const Vec4 truth = quat::fromEulerZYX<double>(0.2, -0.1, 0.8);
    const Vec3 acc = bodyAccelerometer(truth), mag = bodyMagnetometer(truth);
    const Vec3 upInBody = acc.normalized();
    const double dt = 0.005;
    for (int i = 0; i < 4000; ++i) f.update(noise.vec(0.003), acc + noise.vec(0.05), mag + noise.vec(0.5), dt);
    REQUIRE(attitudeError(f.quaternion(), truth) < 0.5 * kDeg);

    const Vec3 magnet(40.0, -25.0, 30.0);  // µT, in the body frame: norm and dip both change
    double worstTilt = 0, worstHeading = 0;
    int disturbed = 0;
    for (int i = 0; i < 2000; ++i) {  // 10 s with the magnet
        const uint16_t flags = f.update(noise.vec(0.003), acc + noise.vec(0.05), mag + magnet + noise.vec(0.5), dt);
        if (flags & kFlagMagnetometerDisturbed) ++disturbed;
        const Vec3 up = quat::rotate<double>(f.quaternion(), upInBody);
        worstTilt = std::max(worstTilt, std::acos(std::min(1.0, up(2))));
        worstHeading = std::max(worstHeading, attitudeError(f.quaternion(), truth));
    }
    CHECK(worstTilt < 0.3 * kDeg);
    CHECK(disturbed > 1900);
    CHECK(worstHeading < 10.0 * kDeg);  // undisturbed AQUA would say 57°
    for (int i = 0; i < 6000; ++i) f.update(noise.vec(0.003), acc + noise.vec(0.05), mag + noise.vec(0.5), dt);
    CHECK(attitudeError(f.quaternion(), truth) < 1.0 * kDeg);
}

TEST_CASE("the paper's levelling (field levelled by the accelerometer) tracks consistent data too") {
    AquaKalmanFilterParameters p;
    p.levelFieldWithPrediction = false;
    CHECK(worstTrackingError(p) < 1e-6);
}

namespace {

// One step of the filter as the paper writes its correction (eqs. 5-9 with C_k = I, the seed's
// form before the three scalar updates): R_k = σ_a² J_a J_aᵀ + σ_f² J_f J_fᵀ + w z zᵀ + 1e-7 I from
// AQUA's Jacobians, K = P⁻ (P⁻ + R)⁻¹, x⁺ = x⁻ + K (z − x⁻) normalised, P⁺ in Joseph form.
// w = 1 is the seed's "no information along z"; w = 0 here means none at all (z's direction
// left out of the measurement). sixD: no magnetometer, the field is the predicted north (the
// filter's 6D pseudo field, header comment) with σ_f = headingNoise6D; `mag` is not used.
struct PaperStep {
    Vec4 q;
    Eigen::Matrix4d P;
};
PaperStep paperStep(const AquaKalmanFilterParameters& p, const Vec4& q0, const Eigen::Matrix4d& P0,
                    const Vec3& gyr, const Vec3& acc, const Vec3& mag, double dt, double alongZ, bool sixD = false) {
    const Eigen::Matrix4d A = quat::rightMatrix<double>(quat::fromRotationVector<double>(gyr * dt));
    const Vec4 qp = (A * q0).normalized();
    const double c = dt * dt / 4 * double(p.gyroscopeNoise) * double(p.gyroscopeNoise);
    Eigen::Matrix4d P = A * P0 * A.transpose() - c * qp * qp.transpose();
    P.diagonal().array() += c + 1e-14;
    const Eigen::Matrix3d predicted = quat::toRotationMatrix<double>(qp);
    const Vec3 l = sixD ? Vec3(0, 1, 0) : Vec3(predicted * mag);
    const double h = std::hypot(l(0), l(1));
    const Vec3 field = predicted.transpose() * Vec3(l(0) / h, l(1) / h, 0);
    Vec4 z;
    Matrix43T<double> ja, jf;
    REQUIRE(aqua9D<double>(acc, field, z, &ja, &jf) == AquaStatus::Ok);
    if (z.dot(qp) < 0) z = -z;
    const double sa2 = double(p.accelerometerNoise) * double(p.accelerometerNoise);
    const double fieldNoise = sixD ? double(p.headingNoise6D) : double(p.magnetometerNoise);
    const double sf2 = fieldNoise * fieldNoise / (h * h);
    Eigen::Matrix4d R = sa2 * ja * ja.transpose() + sf2 * jf * jf.transpose();
    R.diagonal().array() += 1e-7;
    if (alongZ > 0) {
        R += alongZ * z * z.transpose();
        const Eigen::Matrix4d K = P * (P + R).inverse();
        const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
        return {(qp + K * (z - qp)).normalized(), (I - K) * P * (I - K).transpose() + K * R * K.transpose()};
    }
    // No information along z: the measurement is Cz = C x + v with C = Bᵀ, B z's tangent basis
    // (Cz = 0), R₃ = C R Cᵀ; the same eqs. 7-9 with this C.
    const Eigen::Matrix<double, 3, 4> C = quat::leftMatrix<double>(z).rightCols<3>().transpose();
    const Eigen::Matrix3d R3 = C * R * C.transpose();
    const Eigen::Matrix<double, 4, 3> K = P * C.transpose() * (C * P * C.transpose() + R3).inverse();
    const Eigen::Matrix4d IKC = Eigen::Matrix4d::Identity() - K * C;
    return {(qp - K * (C * qp)).normalized(), IKC * P * IKC.transpose() + K * R3 * K.transpose()};
}

// The covariance of the attitude error in the tangent space at q (Ξ(q)ᵀ P Ξ(q), Ξ(q) v = q ⊗ (0, v)).
Eigen::Matrix3d tangentCovariance(const Eigen::Matrix4d& P, const Vec4& q) {
    const Eigen::Matrix<double, 4, 3> xi = quat::leftMatrix<double>(q).rightCols<3>();
    return xi.transpose() * P * xi;
}

}  // namespace

// The filter takes R_k's three tangent directions as three scalar updates (header comment); the
// direction of z itself it leaves out (no information, where the seed's form had unit variance).
// Against the paper's full-matrix form, one step from the same state, with the estimate moved off
// by 0-20° every 50 steps (the offsets add up): with no information along z it is the same filter
// to rounding (measured 4e-13°); with the seed's unit variance there the attitude differs by less
// than 1% of the correction (measured 6e-5° at 5°, 0.006° on a 1.1° correction).
TEST_CASE("the three scalar updates are the paper's matrix correction with AQUA's Jacobian R") {
    AquaKalmanFilterParameters p;
    p.accelerometerTimeConstant = 0;     // AQUA sees the sample itself
    p.accelerationDeviationScale = 0;    // Σ_a not inflated
    p.magneticNormDeviationScale = 0;    // Σ_f not inflated
    p.magneticDipDeviationScale = 0;
    p.restBiasEstimation = false;
    Noise noise(5);
    const Vec3 omega(0.5, -0.3, 0.8);
    const double dt = 0.01;
    for (double offsetDeg : {0.0, 1.0, 5.0, 20.0}) {
        CAPTURE(offsetDeg);
        FilterD f(p);
        Vec4 truth = quat::fromEulerZYX<double>(0.4, -0.3, 1.2);
        double worstExact = 0, worstSeed = 0, worstCovariance = 0, smallestCorrection = 1e9;
        for (int i = 0; i < 400; ++i) {
            truth = quat::multiply<double>(truth, quat::fromRotationVector<double>(omega * dt));
            const Vec3 gyr = omega + noise.vec(0.01), acc = bodyAccelerometer(truth) + noise.vec(0.3),
                       mag = bodyMagnetometer(truth) + noise.vec(1.0);
            if (i >= 100 && i % 50 == 0) {
                // From a converged P, the estimate moved off by the offset: one step compared.
                const Vec4 off = quat::fromRotationVector<double>(noise.vec(1.0).normalized() * offsetDeg * kDeg);
                REQUIRE(f.setQuaternion(quat::multiply<double>(off, f.quaternion())));
                const Vec4 q0 = f.quaternion();
                const Eigen::Matrix4d P0 = f.covariance();
                f.update(gyr, acc, mag, dt);
                const PaperStep exact = paperStep(p, q0, P0, gyr, acc, mag, dt, 0);
                const PaperStep seed = paperStep(p, q0, P0, gyr, acc, mag, dt, 1.0);
                worstExact = std::max(worstExact, attitudeError(f.quaternion(), exact.q));
                worstSeed = std::max(worstSeed, attitudeError(f.quaternion(), seed.q));
                const Vec4 predicted = (quat::rightMatrix<double>(quat::fromRotationVector<double>(gyr * dt)) * q0);
                smallestCorrection = std::min(smallestCorrection, attitudeError(exact.q, predicted.normalized()));
                const Eigen::Matrix3d t = tangentCovariance(exact.P, exact.q);
                worstCovariance = std::max(worstCovariance, (tangentCovariance(f.covariance(), exact.q) - t).norm() / t.norm());
            } else {
                f.update(gyr, acc, mag, dt);
            }
        }
        MESSAGE("offset " << offsetDeg << "°: vs exact " << worstExact / kDeg << "°, vs seed " << worstSeed / kDeg
                << "°, smallest correction " << smallestCorrection / kDeg << "°, covariance " << worstCovariance);
        CHECK(worstExact < 1e-9 * kDeg);
        CHECK(worstCovariance < 1e-10);
        CHECK(worstSeed < 0.01 * smallestCorrection + 1e-6 * kDeg);
    }
}

// The same comparison without a magnetometer: the 6D correction (the predicted north as the field,
// its variance headingNoise6D²) is the paper's matrix correction with that field, to rounding.
TEST_CASE("6D: the three scalar updates are the paper's matrix correction with the predicted north as the field") {
    AquaKalmanFilterParameters p;
    p.accelerometerTimeConstant = 0;
    p.accelerationDeviationScale = 0;
    p.restBiasEstimation = false;
    Noise noise(7);
    const Vec3 omega(-0.4, 0.6, 0.3);
    const double dt = 0.01;
    for (double offsetDeg : {0.0, 2.0, 10.0}) {
        CAPTURE(offsetDeg);
        FilterD f(p);
        Vec4 truth = quat::fromEulerZYX<double>(-0.2, 0.5, 2.0);
        double worstExact = 0, worstCovariance = 0;
        for (int i = 0; i < 300; ++i) {
            truth = quat::multiply<double>(truth, quat::fromRotationVector<double>(omega * dt));
            const Vec3 gyr = omega + noise.vec(0.01), acc = bodyAccelerometer(truth) + noise.vec(0.3);
            if (i == 0) {
                f.update(gyr, acc, bodyMagnetometer(truth), dt);  // initialised with a heading
            } else if (i >= 100 && i % 50 == 0) {
                const Vec4 off = quat::fromRotationVector<double>(noise.vec(1.0).normalized() * offsetDeg * kDeg);
                REQUIRE(f.setQuaternion(quat::multiply<double>(off, f.quaternion())));
                const Vec4 q0 = f.quaternion();
                const Eigen::Matrix4d P0 = f.covariance();
                f.update(gyr, acc, dt);
                const PaperStep exact = paperStep(p, q0, P0, gyr, acc, Vec3::Zero(), dt, 0, true);
                worstExact = std::max(worstExact, attitudeError(f.quaternion(), exact.q));
                const Eigen::Matrix3d t = tangentCovariance(exact.P, exact.q);
                worstCovariance = std::max(worstCovariance, (tangentCovariance(f.covariance(), exact.q) - t).norm() / t.norm());
            } else {
                f.update(gyr, acc, dt);
            }
        }
        MESSAGE("6D offset " << offsetDeg << "°: vs exact " << worstExact / kDeg << "°, covariance " << worstCovariance);
        CHECK(worstExact < 1e-9 * kDeg);
        CHECK(worstCovariance < 1e-10);
    }
}
