#include <doctest/doctest.h>

#include <random>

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
