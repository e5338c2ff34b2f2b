#include <doctest/doctest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "allocation_counter.hpp"
#include "core/aqua.hpp"
#include "core/multiplicative_kalman_filter.hpp"
#include "test_support.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {

using MekfD = MultiplicativeKalmanFilterT<double>;
using MekfF = MultiplicativeKalmanFilterT<float>;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

// A tumbling motion at time t (rad/s, body frame).
Vec3 tumble(double t) { return Vec3(1.5 * std::sin(0.7 * t), std::cos(0.4 * t), 0.8 * std::sin(0.3 * t + 1.0)); }

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// A random symmetric positive definite covariance with the MEKF's scales (rad², rad²/s, rad²/s²).
Mat6 randomCovariance(Noise& noise, double headingVariance) {
    Mat6 a;
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) a(i, j) = noise.vec(1.0)(0) * (i < 3 ? 0.05 : 0.01);
    Mat6 p = a * a.transpose() + Mat6::Identity() * 1e-6;
    const double scale = std::sqrt(headingVariance / p(2, 2));
    p.row(2) *= scale;
    p.col(2) *= scale;
    return p;
}

}  // namespace

namespace strapdown {
// The MEKF's private steps, for the tests below that compare them with their textbook forms.
template <typename S> struct MultiplicativeKalmanFilterInternals {
    using Filter = MultiplicativeKalmanFilterT<S>;
    static Mat6& covariance(Filter& f) { return f.state_.P; }
    static Vec6& errorState(Filter& f) { return f.state_.dx; }
    static void setCorrected(Filter& f, bool corrected) { f.state_.corrected = corrected; }
    static void predict(Filter& f, const Eigen::Matrix3d& R, double dt, double theta2) { f.predictCovariance(R, dt, theta2); }
    static bool update(Filter& f, int index, double innovation, double variance, bool headingOnly, bool keepBias,
                       bool outlierTest, const Vec3* fixed) {
        const uint8_t options = (headingOnly ? Filter::kHeadingOnly : 0) | (keepBias ? Filter::kKeepBias : 0) |
                                (outlierTest ? Filter::kOutlierTest : 0);
        return f.scalarUpdate(index, innovation, variance, options, fixed);
    }
    static void correctBiasAtRest(Filter& f, const Vec3& gyr) { f.correctBiasAtRest(gyr); }
    static void correctTilt(Filter& f, const Vec3& acc, uint8_t axes) {
        f.correctTilt(quat::toRotationMatrix<double>(f.state_.q), acc, acc.squaredNorm(), 0.01, false, axes);
    }
    static constexpr uint8_t kX = Filter::kTiltAxisX, kY = Filter::kTiltAxisY, kBoth = Filter::kBothTiltAxes;
    static void inject(Filter& f) { f.inject(); }
    static bool beyondThreeSigma(S nu, S s) { return Filter::beyondThreeSigma(nu, s); }
};
}  // namespace strapdown

using Internals = MultiplicativeKalmanFilterInternals<double>;

TEST_CASE("the MEKF parameters' defaults, copied from their constant image, are the documented values") {
    // The constructor copies one image over the struct (multiplicative_kalman_filter.cpp); these are
    // the values the members' default initialisers held before, exactly, member by member.
    const MultiplicativeKalmanFilterParameters p;
    CHECK(p.gyroscopeNoise == 0.007f);
    CHECK(p.biasRandomWalk == 1e-6f);
    CHECK(p.initialBiasSigma == 0.01f);
    CHECK(p.initialTiltSigma == 0.05f);
    CHECK(p.initialHeadingSigma == 0.2f);
    CHECK(p.accelerometerNoise == 0.1f);
    CHECK(p.accelerometerTimeConstant == 3.0f);
    CHECK(p.accelerationDeviationScale == 10.0f);
    CHECK(p.motionBiasAccelerationThreshold == 0.5f);
    CHECK(p.magnetometerNoise == 1.5f);
    CHECK(p.magneticNormDeviationScale == 2.0f);
    CHECK(p.magneticDipDeviationScale == 0.3f);
    CHECK(p.magneticReferenceTimeConstant == 30.0f);
    CHECK(p.restGyroscopeNoise == 0.003f);
    CHECK(p.restGyroscopeThreshold == 0.035f);
    CHECK(p.restAccelerometerThreshold == 0.5f);
    CHECK(p.restMinimumTime == 1.5f);
    CHECK(p.maximumGyroscopeBias == 0.1f);
    CHECK(p.gravity == 9.80665f);
    CHECK(p.maximumAngularRate == 40.0f);
    CHECK(p.minimumAcceleration == 0.5f);
    CHECK(p.maximumAcceleration == 320.0f);
    CHECK(p.minimumMagneticField == 1.0f);
    CHECK(p.maximumMagneticField == 5000.0f);
    CHECK(p.maximumTimeStep == 1.0f);
}

TEST_CASE("the covariance prediction is the textbook Phi P Phi^T + Q, and the heading cap D P D") {
    Noise noise(99);
    const MultiplicativeKalmanFilterParameters p;
    const double dt = 0.0035;
    for (int trial = 0; trial < 50; ++trial) {
        const bool capped = trial % 5 == 4;  // heading variance beyond π² after the prediction
        MekfD f;
        const Mat6 before = randomCovariance(noise, capped ? 12.0 : 0.01);
        Internals::covariance(f) = before;
        const Vec3 axis = noise.vec(1.0);
        const Eigen::Matrix3d R = quat::toRotationMatrix<double>(quat::fromAxisAngle<double>(axis.normalized(), 2.0 * trial));
        Internals::predict(f, R, dt, 0.0);
        Mat6 phi = Mat6::Identity();
        phi.block<3, 3>(0, 3) = -R * dt;
        Vec6 q;
        const double gyro = double(p.gyroscopeNoise) * double(p.gyroscopeNoise) * dt * dt;
        const double bias = double(p.biasRandomWalk) * double(p.biasRandomWalk) * dt;
        q << gyro, gyro, gyro, bias, bias, bias;
        Mat6 expected = phi * before * phi.transpose();
        expected.diagonal() += q;
        if (capped) {
            REQUIRE(expected(2, 2) > kPi * kPi);
            Vec6 d = Vec6::Ones();
            d(2) = std::sqrt(kPi * kPi / expected(2, 2));
            expected = d.asDiagonal() * expected * d.asDiagonal();
        }
        const Mat6& after = Internals::covariance(f);
        CHECK((after - expected).cwiseAbs().maxCoeff() < 1e-15 + 1e-13 * expected.cwiseAbs().maxCoeff());
        CHECK((after - after.transpose()).cwiseAbs().maxCoeff() == 0.0);
        // A rotation θ adds κ² |θ|² to the inclination variances only.
        MekfD g;
        Internals::covariance(g) = before;
        Internals::predict(g, R, dt, 1e-4);
        Mat6 added = Internals::covariance(g) - after;
        CHECK(added(0, 0) > 0);
        CHECK(std::abs(added(1, 1) - added(0, 0)) < 1e-3 * added(0, 0));  // the same term, P's rounding apart
        added(0, 0) = added(1, 1) = 0;
        if (!capped) CHECK(added.cwiseAbs().maxCoeff() == 0.0);
    }
}

// The outlier test's shortcut on the exponents decides as ν² > 9 s does, for every pair: near 3 σ
// (where the products decide), far inside (where the exponents do), and at the edges (zero,
// subnormal, negative, infinite, NaN).
template <typename S> void checkThreeSigmaTest(unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const S inf = std::numeric_limits<S>::infinity(), nan = std::numeric_limits<S>::quiet_NaN();
    const S tiny = std::numeric_limits<S>::denorm_min(), smallest = std::numeric_limits<S>::min();
    const S edges[] = {S(0), -S(0), tiny, -tiny, smallest, S(1), S(-1), S(3), S(9), inf, -inf, nan, std::numeric_limits<S>::max()};
    int beyond = 0, within = 0;
    for (const S nu : edges)
        for (const S s : edges) CHECK(MultiplicativeKalmanFilterInternals<S>::beyondThreeSigma(nu, s) == (nu * nu > S(9) * s));
    for (int i = 0; i < 200000; ++i) {
        const S s = S(std::pow(10.0, 12.0 * u(rng)));
        const S ratio = S(i % 2 ? 3.0 * (1.0 + 0.01 * u(rng)) : 4.0 * std::abs(u(rng)));  // |ν| / σ
        const S nu = ratio * std::sqrt(s) * (u(rng) < 0 ? S(-1) : S(1));
        const bool expected = nu * nu > S(9) * s;
        REQUIRE(MultiplicativeKalmanFilterInternals<S>::beyondThreeSigma(nu, s) == expected);
        beyond += expected;
        within += !expected;
    }
    CHECK(beyond > 40000);
    CHECK(within > 40000);
}

TEST_CASE("the outlier test on the exponents first decides as nu^2 > 9 s") {
    checkThreeSigmaTest<float>(3);
    checkThreeSigmaTest<double>(4);
}

TEST_CASE("every kind of scalar update is the Joseph form with its masked or projected gain") {
    Noise noise(7);
    struct Case {
        int index;
        bool headingOnly, keepBias, outlier, sixD, corrected;
    };
    const Case cases[] = {
        {0, false, false, false, false, false},  // 9D tilt, the step's first correction
        {1, false, false, false, false, true},   // 9D tilt after another
        {0, false, true, false, false, true},    // tilt under acceleration: no bias
        {2, true, false, false, false, true},    // heading
        {2, true, true, false, false, true},     // heading, disturbed field
        {1, false, false, true, false, true},    // outlier: no bias
        {4, false, false, false, false, true},   // bias at rest
        {0, false, false, false, true, false},   // 6D tilt: no heading, bias without its vertical part
        {1, false, false, false, true, true},
        {1, false, true, false, true, true},     // 6D under acceleration
        {0, false, false, true, true, true},     // 6D outlier
    };
    for (int round = 0; round < 20; ++round)
        for (const Case& c : cases) {
            MekfD f;
            const Mat6 before = randomCovariance(noise, 0.04);
            Vec6 dx0 = Vec6::Zero();
            if (c.corrected) dx0 = Vec6(noise.vec(1e-3)(0), noise.vec(1e-3)(0), noise.vec(1e-3)(0), noise.vec(1e-4)(0),
                                        noise.vec(1e-4)(0), noise.vec(1e-4)(0));
            Internals::covariance(f) = before;
            Internals::errorState(f) = dx0;
            Internals::setCorrected(f, c.corrected);
            const double variance = 1e-4;
            const double s = before(c.index, c.index) + variance;
            // An outlier is 4 σ off; otherwise 0.5 σ.
            const double innovation = dx0(c.index) + (c.outlier ? 4.0 : 0.5) * std::sqrt(s);
            const Vec3 vertical = noise.vec(1.0).normalized();
            const bool flagged = Internals::update(f, c.index, innovation, variance, c.headingOnly, c.keepBias, true,
                                                   c.sixD ? &vertical : nullptr);
            CHECK(flagged == c.outlier);
            Mat6 w = Mat6::Identity();  // the gain's rows
            if (c.headingOnly) w(0, 0) = w(1, 1) = 0;
            if (c.sixD) w(2, 2) = 0;
            if (c.keepBias || c.outlier) w.block<3, 3>(3, 3).setZero();
            else if (c.sixD) w.block<3, 3>(3, 3) = Eigen::Matrix3d::Identity() - vertical * vertical.transpose();
            Vec6 h = Vec6::Zero();
            h(c.index) = 1;
            const Vec6 k = w * before * h / (h.dot(before * h) + variance);
            const Mat6 a = Mat6::Identity() - k * h.transpose();
            const Mat6 expected = a * before * a.transpose() + variance * k * k.transpose();
            const Vec6 expectedDx = dx0 + k * (innovation - dx0(c.index));
            const Mat6& after = Internals::covariance(f);
            CHECK((after - expected).cwiseAbs().maxCoeff() < 1e-15);
            CHECK((after - after.transpose()).cwiseAbs().maxCoeff() == 0.0);
            CHECK((Internals::errorState(f) - expectedDx).cwiseAbs().maxCoeff() < 1e-15);
            CHECK(after(c.index, c.index) > 0);
        }
}

TEST_CASE("MEKF initialises from AQUA and tracks consistent data exactly") {
    MekfD f;
    const Vec4 q0 = quat::fromEulerZYX<double>(-0.5, 0.3, 1.0);
    const Vec3 omega(0.8, 0.2, -0.5);
    const double dt = 1.0 / 285.7;
    const uint16_t first = f.update(omega, bodyAccelerometer(q0), bodyMagnetometer(q0), dt);
    CHECK((first & kFlagInitializedNow) != 0);
    CHECK(attitudeError(f.quaternion(), q0) < 1e-9);
    double worst = 0;
    for (int i = 1; i <= 3000; ++i) {
        const Vec4 truth = quat::multiply<double>(q0, quat::fromRotationVector<double>(omega * (i * dt)));
        f.update(omega, bodyAccelerometer(truth), bodyMagnetometer(truth), dt);
        worst = std::max(worst, attitudeError(f.quaternion(), truth));
    }
    CHECK(worst < 1e-6);
    CHECK(f.gyroscopeBias().norm() < 1e-6);
}

// The MEKF composes AQUA's attitude of its own rotation code (aquaInitialAttitude): the quaternion
// aqua9D gives (the same branch, the same sign) to rounding, and aqua6D's bit for bit without a
// heading (no field, or one too close to vertical), on both of eq. 25's branches.
template <typename S> void checkInitialAttitudeIsAqua(double tolerance) {
    using V3 = Vector3T<S>;
    using V4 = Vector4T<S>;
    Noise noise(2024);
    int headings = 0, withoutHeading = 0, lowerBranch = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        const Vec3 a = noise.vec(1.0).normalized() * (2.0 + 0.001 * (trial % 28000));
        Vec3 m = noise.vec(30.0);
        if (trial % 7 == 3) m = a.normalized() * -40.0 + noise.vec(0.1);  // within ~0.2° of vertical: no heading
        const V3 acc = a.cast<S>(), mag = m.cast<S>();
        const bool nineD = trial % 5 != 0;
        MultiplicativeKalmanFilterT<S> f;
        const uint16_t flags = nineD ? f.update(V3::Zero(), acc, mag, S(0.01)) : f.update(V3::Zero(), acc, S(0.01));
        REQUIRE((flags & kFlagInitializedNow) != 0);
        V4 expected;
        const AquaStatus status = nineD ? aqua9D<S>(acc, mag, expected) : aqua6D<S>(acc, expected);
        REQUIRE(status != AquaStatus::AccelerometerInvalid);
        const V4 q = f.quaternion();
        if (nineD && status == AquaStatus::Ok) {
            ++headings;
            // Rounding, amplified where the heading is ill-conditioned: by |m| / |m_h|, m_h the
            // field's part normal to a (at most 100: a field closer to vertical gives no heading).
            const Vec3 up = a.normalized();
            const double conditioning = m.norm() / (m - m.dot(up) * up).norm();
            CHECK((q - expected).cwiseAbs().maxCoeff() < tolerance * conditioning);
        } else {
            ++withoutHeading;
            for (int i = 0; i < 4; ++i) CHECK(sameBits(q(i), expected(i)));
        }
        if (a(2) < 0) ++lowerBranch;
    }
    CHECK(headings > 10000);
    CHECK(withoutHeading > 4000);
    CHECK(lowerBranch > 8000);
}

TEST_CASE("the MEKF's initial attitude is AQUA's: aqua9D's to rounding, aqua6D's exactly") {
    checkInitialAttitudeIsAqua<double>(1e-14);
    checkInitialAttitudeIsAqua<float>(1e-6);
}

TEST_CASE("a constant gyroscope bias is learned at rest within seconds") {
    Noise noise(4242);
    const Vec3 bias(0.0087, -0.005, 0.006);  // 0.5, −0.29, 0.34 °/s
    const Vec4 truth = quat::fromEulerZYX<double>(0.2, -0.3, 1.1);
    MekfD f;
    const double dt = 0.005;
    for (int i = 0; i < 1000; ++i)  // 5 s still
        f.update(bias + noise.vec(0.003), bodyAccelerometer(truth) + noise.vec(0.05), bodyMagnetometer(truth) + noise.vec(0.5), dt);
    CHECK(f.atRest());
    CHECK((f.gyroscopeBias() - bias).norm() < 0.02 * kDeg);  // 0.02 °/s after 3.5 s of detected rest
    CHECK(attitudeError(f.quaternion(), truth) < 0.5 * kDeg);  // the 1.5 s before rest, at 0.6 °/s
}

TEST_CASE("a long rest converges the bias to the noise floor") {
    Noise noise(4242);
    const Vec3 bias(-0.004, 0.007, 0.002);
    const Vec4 truth = quat::fromEulerZYX<double>(0.0, 0.1, -2.0);
    MekfD f;
    const double dt = 0.005;
    for (int i = 0; i < 120000; ++i)  // 10 minutes
        f.update(bias + noise.vec(0.003), bodyAccelerometer(truth) + noise.vec(0.05), bodyMagnetometer(truth) + noise.vec(0.5), dt);
    // σ/√N for N ≈ 1.2e5 samples of σ = 0.003 rad/s is 9e-6 rad/s: allow five times that.
    CHECK((f.gyroscopeBias() - bias).norm() < 5e-5);
}

TEST_CASE("at rest, one axis a step on the mean of its readings learns what every axis every step does") {
    // The rest correction (correctBiasAtRest) against the three scalar updates a step it replaced,
    // each axis with each reading (H = [0 I], R = σ_rest² I): from the same state, on the same
    // noisy readings of a constant bias, with the same predictions between. For a constant bias
    // the mean of n readings with σ²/n carries what the n readings do: the estimates agree to a
    // fraction of their own uncertainty, and so do the bias variances.
    Noise noise(77);
    const Vec3 bias(0.004, -0.006, 0.0025);
    const double dt = 0.01, sigma = 0.003;  // 100 Hz; restGyroscopeNoise's default
    MekfD turned, every;
    const Vec3 up = bodyAccelerometer(quat::fromEulerZYX<double>(0.0, 0.0, 0.0));
    turned.update(bias, up, dt);  // initialises both alike (AQUA), P diagonal
    every.update(bias, up, dt);
    const Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    for (int k = 0; k < 600; ++k) {  // 6 s
        const Vec3 reading = bias + noise.vec(sigma);
        for (MekfD* f : {&turned, &every}) Internals::predict(*f, R, dt, 0.0);
        Internals::correctBiasAtRest(turned, reading);
        Internals::inject(turned);
        for (int i = 0; i < 3; ++i)
            Internals::update(every, 3 + i, reading(i) - every.gyroscopeBias()(i), sigma * sigma, false, false, false, nullptr);
        Internals::inject(every);
    }
    const Mat6& P = Internals::covariance(turned);
    const Mat6& Q = Internals::covariance(every);
    for (int i = 0; i < 3; ++i) {
        const double uncertainty = std::sqrt(Q(3 + i, 3 + i));  // ~σ/√600 = 1.2e-4 rad/s
        // (x's last two readings and y's last one are still in their sums: ~σ/600 each)
        CHECK(std::abs(turned.gyroscopeBias()(i) - every.gyroscopeBias()(i)) < 0.25 * uncertainty);
        CHECK(std::abs(turned.gyroscopeBias()(i) - bias(i)) < 4 * uncertainty);
        CHECK(std::abs(P(3 + i, 3 + i) / Q(3 + i, 3 + i) - 1.0) < 0.01);  // relative (Approx's scale is 1)
    }
    CHECK(Q(3, 3) < 1.1 * sigma * sigma / 600);  // the information of 600 readings, and no more
}

TEST_CASE("at rest, the tilt axes in turn with half the variance learn what both axes every step do") {
    // The tilt at rest (step(): x and y on alternate steps, each with R_a / 2) against both axes at
    // every step, from the same state 2° off level, on the same noisy level readings, with the same
    // predictions between: the tilts and their variances agree.
    Noise noise(91);
    const double dt = 0.01;
    MekfD turned, both;
    const Vec3 tilted = bodyAccelerometer(quat::fromEulerZYX<double>(2.0 * kDeg, -1.5 * kDeg, 0.0));
    turned.update(Vec3::Zero(), tilted, dt);  // initialises both alike (AQUA), 2° off
    both.update(Vec3::Zero(), tilted, dt);
    const Vec3 level = bodyAccelerometer(quat::fromEulerZYX<double>(0.0, 0.0, 0.0));
    for (int k = 0; k < 1000; ++k) {  // 10 s
        const Vec3 reading = level + noise.vec(0.05);
        for (MekfD* f : {&turned, &both}) Internals::predict(*f, quat::toRotationMatrix<double>(f->quaternion()), dt, 0.0);
        Internals::correctTilt(turned, reading, k % 2 ? Internals::kY : Internals::kX);
        Internals::correctTilt(both, reading, Internals::kBoth);
        Internals::inject(turned);
        Internals::inject(both);
    }
    const Mat6& P = Internals::covariance(turned);
    const Mat6& Q = Internals::covariance(both);
    for (int i = 0; i < 2; ++i) CHECK(std::abs(P(i, i) / Q(i, i) - 1.0) < 0.02);
    const Vec3 e = quat::toEulerZYX<double>(turned.quaternion()), f = quat::toEulerZYX<double>(both.quaternion());
    CHECK(std::abs(e(0)) < 0.1 * kDeg);  // both converged from 2° (τ_a = 3 s: 10 s is over three of them)
    CHECK(std::abs(e(0) - f(0)) < 0.02 * kDeg);
    CHECK(std::abs(e(1) - f(1)) < 0.02 * kDeg);
}

TEST_CASE("the bias is also learned during motion, without any rest") {
    Noise noise(4242);
    const Vec3 bias(0.006, -0.004, 0.008);
    MekfD f;
    const double dt = 0.005;
    Vec4 truth = quat::fromEulerZYX<double>(0.2, -0.1, 0.5);
    for (int i = 0; i < 36000; ++i) {  // 3 minutes of tumbling
        const Vec3 omega = tumble(i * dt);
        truth = quat::multiply<double>(truth, quat::fromRotationVector<double>(omega * dt));
        f.update(omega + bias + noise.vec(0.003), bodyAccelerometer(truth) + noise.vec(0.05),
                 bodyMagnetometer(truth) + noise.vec(0.5), dt);
        REQUIRE_FALSE(f.atRest());
    }
    const double initial = bias.norm();
    CHECK((f.gyroscopeBias() - bias).norm() < 0.25 * initial);
    CHECK(attitudeError(f.quaternion(), truth) < 1.0 * kDeg);
}

TEST_CASE("a magnet near the sensor never changes inclination, and heading recovers") {
    Noise noise(4242);
    MekfD f;
    const Vec4 truth = quat::fromEulerZYX<double>(0.2, -0.1, 0.8);
    const Vec3 acc = bodyAccelerometer(truth), mag = bodyMagnetometer(truth);
    const Vec3 upInBody = acc.normalized();
    const double dt = 0.005;
    for (int i = 0; i < 4000; ++i) f.update(noise.vec(0.003), acc + noise.vec(0.05), mag + noise.vec(0.5), dt);
    REQUIRE(attitudeError(f.quaternion(), truth) < 0.5 * kDeg);
    const Vec3 biasBefore = f.gyroscopeBias();

    const Vec3 magnet(40.0, -25.0, 30.0);  // µT in the body frame
    double worstTilt = 0, worstHeading = 0;
    int disturbed = 0;
    for (int i = 0; i < 4000; ++i) {  // 20 s with the magnet
        const uint16_t flags = f.update(noise.vec(0.003), acc + noise.vec(0.05), mag + magnet + noise.vec(0.5), dt);
        if (flags & kFlagMagnetometerDisturbed) ++disturbed;
        const Vec3 up = quat::rotate<double>(f.quaternion(), upInBody);
        worstTilt = std::max(worstTilt, std::acos(std::min(1.0, up(2))));
        worstHeading = std::max(worstHeading, attitudeError(f.quaternion(), truth));
    }
    CHECK(worstTilt < 0.2 * kDeg);
    CHECK(disturbed > 3900);
    CHECK(worstHeading < 10.0 * kDeg);  // AQUA on the disturbed field alone: 57°
    CHECK((f.gyroscopeBias() - biasBefore).norm() < 0.01 * kDeg);  // the magnet taught nothing
    for (int i = 0; i < 8000; ++i) f.update(noise.vec(0.003), acc + noise.vec(0.05), mag + noise.vec(0.5), dt);
    CHECK(attitudeError(f.quaternion(), truth) < 1.0 * kDeg);
}

TEST_CASE("bad inputs never enter the MEKF and are flagged") {
    MekfD f;
    const Vec4 truth = quat::fromEulerZYX<double>(0.1, 0.2, 0.3);
    const Vec3 acc = bodyAccelerometer(truth), mag = bodyMagnetometer(truth);
    CHECK((f.update(Vec3::Zero(), Vec3(kNaN, 0, 0), mag, 0.01) & kFlagAccelerometerRejected) != 0);
    CHECK_FALSE(f.initialized());
    f.update(Vec3::Zero(), acc, mag, 0.01);
    REQUIRE(f.initialized());
    const Vec4 before = f.quaternion();
    CHECK((f.update(Vec3(kNaN, 0, 0), acc, mag, 0.01) & kFlagGyroscopeRejected) != 0);
    CHECK((f.update(Vec3(100, 0, 0), acc, mag, 0.01) & kFlagGyroscopeRejected) != 0);
    CHECK((f.update(Vec3(0.5, 0, 0), acc, mag, -1.0) & kFlagTimeStepRejected) != 0);
    CHECK((f.update(Vec3(0.5, 0, 0), acc, mag, kNaN) & kFlagTimeStepRejected) != 0);
    CHECK((f.update(Vec3::Zero(), Vec3(0, 0, 0), mag, 0.01) & kFlagAccelerometerRejected) != 0);
    CHECK((f.update(Vec3::Zero(), acc, Vec3(kNaN, 0, 0), 0.01) & kFlagMagnetometerRejected) != 0);
    CHECK((f.update(Vec3::Zero(), acc, acc * 5.0, 0.01) & kFlagMagnetometerDegenerate) != 0);
    CHECK(attitudeError(f.quaternion(), before) < 1e-6);
    CHECK(f.gyroscopeBias().allFinite());
    CHECK(smallestEigenvalue(f.covariance()) > 0);
    f.reset();
    CHECK_FALSE(f.initialized());
    CHECK((f.update(Vec3::Zero(), acc, mag, 0.01) & kFlagInitializedNow) != 0);
}

TEST_CASE("6D: heading follows the gyroscope, its variance is capped, inclination is corrected") {
    Noise noise(4242);
    MekfD f;
    const Vec4 start = quat::fromEulerZYX<double>(0.0, 0.0, 1.0);
    f.update(Vec3::Zero(), bodyAccelerometer(start), 0.005);
    f.setQuaternion(start);
    for (int i = 0; i < 2000; ++i) f.update(Vec3(0, 0, 0.5), bodyAccelerometer(start) + noise.vec(0.02), 0.005);
    // 10 s at 0.5 rad/s about the vertical: 5 rad more. The vertical bias is unobservable without
    // a magnetometer, so the estimate must not invent one and the heading follows the gyroscope.
    const double yaw = quat::toEulerZYX<double>(f.quaternion())(2);
    CHECK(std::abs(std::remainder(yaw - (1.0 + 5.0), 2 * kPi)) < 1.0 * kDeg);
    CHECK(std::abs(f.gyroscopeBias()(2)) < 0.05 * kDeg);
    CHECK((f.flags() & kFlagMagnetometerAbsent) != 0);
    for (int i = 0; i < 200000; ++i) f.update(noise.vec(0.003), bodyAccelerometer(start) + noise.vec(0.02), 0.005);
    CHECK(f.covariance()(2, 2) <= kPi * kPi * 1.0001);
    CHECK(smallestEigenvalue(f.covariance()) > 0);
}

TEST_CASE("10^7 noisy float MEKF steps keep |q| = 1 and P SPD, with no allocation") {
    Noise noise(4242);
    MekfF f;
    const double dt = 0.0035;
    Vec4 truth = quat::fromEulerZYX<double>(0.3, 0.2, 0.1);
    Vec3 omega(0.5, -0.3, 0.8);
    double worstNorm = 0, worstEigen = 1e30;
    strapdown_test::AllocationScope allocations;
    for (long i = 0; i < 10000000L; ++i) {
        if (i % 20000 == 0) omega = noise.vec(1.5);
        truth = quat::multiply<double>(truth, quat::fromRotationVector<double>(omega * dt));
        const Vec3 gyr = omega + Vec3(0.003, -0.002, 0.004) + noise.vec(0.01);
        const Vec3 acc = bodyAccelerometer(truth) + noise.vec(0.3);
        const Vec3 mag = bodyMagnetometer(truth) + noise.vec(1.0);
        if (i % 3 == 0)
            f.update(gyr.cast<float>(), acc.cast<float>(), float(dt));
        else
            f.update(gyr.cast<float>(), acc.cast<float>(), mag.cast<float>(), float(dt));
        if (i % 100000 == 0) {
            truth.normalize();
            worstNorm = std::max(worstNorm, std::abs(double(f.quaternion().norm()) - 1.0));
            worstEigen = std::min(worstEigen, smallestEigenvalue(f.covariance()));
        }
    }
    CHECK(allocations.count() == 0);
    CHECK(worstNorm < 1e-6);
    CHECK(worstEigen > 0);
    CHECK(attitudeError(f.quaternion().cast<double>(), truth.normalized()) < 5 * kDeg);
}

TEST_CASE("MEKF in float and double agree") {
    Noise noise(4242);
    MekfF ff;
    MekfD fd;
    Vec4 truth = quat::fromEulerZYX<double>(0.3, 0.2, 0.1);
    const double dt = 0.0035;
    double worst = 0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3 omega = tumble(i * dt);
        truth = quat::multiply<double>(truth, quat::fromRotationVector<double>(omega * dt));
        const Vec3 gyr = omega + noise.vec(0.01), acc = bodyAccelerometer(truth) + noise.vec(0.2),
                   mag = bodyMagnetometer(truth) + noise.vec(0.8);
        ff.update(gyr.cast<float>(), acc.cast<float>(), mag.cast<float>(), float(dt));
        fd.update(gyr, acc, mag, dt);
        worst = std::max(worst, attitudeError(ff.quaternion().cast<double>(), fd.quaternion()));
    }
    CHECK(worst < 0.01 * kDeg);
}

TEST_CASE("after reset() the MEKF starts again exactly as a new one, bit for bit") {
    // initialise() sets only q and P's diagonal: it relies on running on the state reset() leaves
    // (b, δx and P zero), which this holds to a filter that has run, been reset, and runs again.
    Noise noise(77);
    MekfF used, fresh;
    const Vec4 truth = quat::fromEulerZYX<double>(0.2, -0.1, 0.7);
    const auto sample = [&](int i, Eigen::Vector3f& gyr, Eigen::Vector3f& acc, Eigen::Vector3f& mag) {
        gyr = (Vec3(0.3 * std::sin(0.01 * i), -0.2, 0.5) + noise.vec(0.01)).cast<float>();
        acc = (bodyAccelerometer(truth) + noise.vec(0.05)).cast<float>();
        mag = (bodyMagnetometer(truth) + noise.vec(0.3)).cast<float>();
    };
    Eigen::Vector3f gyr, acc, mag;
    for (int i = 0; i < 500; ++i) {
        sample(i, gyr, acc, mag);
        used.update(gyr, acc, mag, 0.01f);
    }
    REQUIRE(used.initialized());
    used.reset();
    for (int i = 0; i < 500; ++i) {
        sample(i, gyr, acc, mag);
        const uint16_t a = used.update(gyr, acc, mag, 0.01f), b = fresh.update(gyr, acc, mag, 0.01f);
        CHECK(a == b);
    }
    CHECK(std::memcmp(used.quaternion().data(), fresh.quaternion().data(), sizeof(float) * 4) == 0);
    CHECK(std::memcmp(used.gyroscopeBias().data(), fresh.gyroscopeBias().data(), sizeof(float) * 3) == 0);
    CHECK(std::memcmp(used.covariance().data(), fresh.covariance().data(), sizeof(float) * 36) == 0);
}
