#include <doctest/doctest.h>

#include <random>

#include "core/low_pass.hpp"
#include "core/rest_bias_estimator.hpp"
#include "test_support.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {
const Vec3 kBias(0.01, -0.005, 0.008);  // rad/s (0.57, −0.29, 0.46 °/s)
const Vec3 kLevel(0.0, 0.0, kGravity);
}  // namespace

TEST_CASE("a still sensor is at rest after the minimum time and its bias is the mean (eq. 3)") {
    Noise noise(777);
    RestBiasEstimatorT<double> estimator;
    const double dt = 0.005;
    int firstRest = -1;
    for (int i = 0; i < 1000; ++i) {  // 5 s
        const bool rest = estimator.update(kBias + noise.vec(0.003), kLevel + noise.vec(0.03), dt);
        if (rest && firstRest < 0) firstRest = i;
    }
    // 1.5 s of stillness are needed; the low-pass filters start at the first sample.
    CHECK(firstRest * dt == doctest::Approx(1.5).epsilon(0.01));
    CHECK(estimator.atRest());
    // 1000 samples of σ = 0.003 rad/s: the mean is good to ~1e-4 rad/s.
    CHECK((estimator.bias() - kBias).norm() < 5e-4);
}

TEST_CASE("motion, turns and taps are not rest, and the last bias is kept through them") {
    Noise noise(777);
    RestBiasEstimatorT<double> estimator;
    const double dt = 0.005;
    for (int i = 0; i < 1000; ++i) estimator.update(kBias + noise.vec(0.003), kLevel + noise.vec(0.03), dt);
    REQUIRE(estimator.atRest());
    const Vec3 learned = estimator.bias();

    // A steady turn at 3 °/s: the low-passed rate is above the 2 °/s threshold.
    for (int i = 0; i < 1000; ++i) {
        CHECK_FALSE(estimator.update(Vec3(0, 0, 0.052) + kBias + noise.vec(0.003), kLevel + noise.vec(0.03), dt));
    }
    // A tap every 0.5 s on an otherwise still sensor.
    for (int i = 0; i < 1000; ++i) {
        const Vec3 tap = (i % 100 == 0) ? Vec3(0, 0, 30.0) : Vec3::Zero();
        estimator.update(kBias + noise.vec(0.003), kLevel + tap + noise.vec(0.03), dt);
        CHECK(estimator.restTime() < 0.5 + 1e-9);
    }
    CHECK_FALSE(estimator.atRest());
    CHECK((estimator.bias() - learned).norm() == 0.0);
}

TEST_CASE("the rest bias is clipped to the maximum") {
    RestDetectionParameters p;
    p.maximumBias = 0.005f;
    RestBiasEstimatorT<double> estimator(p);
    for (int i = 0; i < 1000; ++i) estimator.update(Vec3(0.02, -0.02, 0.001), kLevel, 0.005);
    REQUIRE(estimator.atRest());
    CHECK(estimator.bias()(0) == doctest::Approx(0.005));
    CHECK(estimator.bias()(1) == doctest::Approx(-0.005));
    CHECK(estimator.bias()(2) == doctest::Approx(0.001));
}

namespace {

// The detector as it was written before its conditions were reordered and its Eigen expressions
// written out (issue 13): the reference the current one must equal bit for bit (its low-pass
// coefficient as the detector forms it since issue 14).
template <typename S> struct ReferenceRestDetector {
    using V3 = Vector3T<S>;
    RestDetectionParameters p;
    V3 gyrLowPass = V3::Zero(), accLowPass = V3::Zero(), bias = V3::Zero();
    bool started = false, pending = false;
    GyroBiasEstimator mean;
    S restTime = S(0), alpha = S(0), alphaDt = S(-1);

    void takeMean() {
        pending = false;
        float m[3];
        if (!mean.bias(m)) return;
        const S limit = S(p.maximumBias);
        for (int i = 0; i < 3; ++i) bias(i) = S(m[i]) > limit ? limit : (S(m[i]) < -limit ? -limit : S(m[i]));
    }
    bool update(const V3& gyr, const V3& acc, S dt) {
        if (!started) {
            gyrLowPass = gyr, accLowPass = acc, started = true;
        } else {
            // α as the filters form it (low_pass.hpp, held to exp() by its own test)
            if (dt != alphaDt) alpha = lowPassCoefficient(dt * (S(1) / S(p.filterTimeConstant))), alphaDt = dt;
            gyrLowPass += alpha * (gyr - gyrLowPass);
            accLowPass += alpha * (acc - accLowPass);
        }
        const S thG = S(p.gyroscopeThreshold), thA = S(p.accelerometerThreshold), g = S(p.gravity);
        const S thG2 = thG * thG, accLowPassNorm2 = accLowPass.squaredNorm();
        const bool still = (gyr - gyrLowPass).squaredNorm() < thG2 && gyrLowPass.squaredNorm() < thG2 &&
                           (acc - accLowPass).squaredNorm() < thA * thA && accLowPassNorm2 > (g - thA) * (g - thA) &&
                           accLowPassNorm2 < (g + thA) * (g + thA);
        if (!still) {
            if (pending) takeMean();
            restTime = S(0);
            mean.reset();
            return false;
        }
        restTime += dt;
        mean.addSample(float(gyr(0)), float(gyr(1)), float(gyr(2)));
        const bool atRest = restTime >= S(p.minimumTime);
        if (atRest) pending = true;
        return atRest;
    }
    const V3& currentBias() {
        if (pending) takeMean();
        return bias;
    }
};

// Still stretches, slow turns, taps and pushes at random, with noise that straddles every threshold.
template <typename S> void checkAgainstReference(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_int_distribution<int> kind(0, 4), length(20, 600);
    RestBiasEstimatorT<S> estimator;
    RestDetectorT<S> detector;  // the detection alone (the MEKF's and the gyroscope calibration's)
    ReferenceRestDetector<S> reference;
    int samples = 0, atRest = 0;
    while (samples < 40000) {
        const int k = kind(rng), len = k == 0 ? 2 * length(rng) : length(rng);  // rests long enough to count
        const double gyrNoise = k == 0 ? 0.003 : k == 1 ? 0.02 : 0.05;
        const Vec3 rate = k == 2 ? Vec3(Vec3(n(rng), n(rng), n(rng)) * 0.03) : Vec3(Vec3::Zero());
        const Vec3 push = k == 3 ? Vec3(Vec3(n(rng), n(rng), n(rng)) * 0.4) : Vec3(Vec3::Zero());
        const double accNoise = k == 4 ? 0.3 : 0.03;
        for (int i = 0; i < len; ++i, ++samples) {
            const Vec3 gyr = kBias + rate + Vec3(n(rng), n(rng), n(rng)) * gyrNoise;
            const Vec3 acc = kLevel + push + Vec3(n(rng), n(rng), n(rng)) * accNoise;
            const S dt = S(i % 97 == 0 ? 0.0051 : 0.005);  // a period that changes now and then
            const bool rest = estimator.update(gyr.cast<S>(), acc.cast<S>(), dt);
            REQUIRE(rest == reference.update(gyr.cast<S>(), acc.cast<S>(), dt));
            REQUIRE(estimator.restTime() == reference.restTime);
            REQUIRE(detector.update(gyr.cast<S>(), acc.cast<S>(), dt) == rest);
            REQUIRE(detector.restTime() == reference.restTime);
            if (i % 7 == 0) REQUIRE(estimator.bias() == reference.currentBias());
            atRest += rest;
        }
    }
    // Both outcomes plentiful, so the equality covers every condition of the detector.
    CHECK(atRest > 2000);
    CHECK(atRest < samples - 2000);
}

}  // namespace

TEST_CASE("the rest detector equals its previous form bit for bit, with its bias and alone (float and double)") {
    checkAgainstReference<float>(1);
    checkAgainstReference<float>(2);
    checkAgainstReference<double>(3);
}
