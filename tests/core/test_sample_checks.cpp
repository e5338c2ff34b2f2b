#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "core/estimator_common.hpp"
#include "core/sample_checks.hpp"
#include "test_support.hpp"

namespace {
using namespace strapdown;

// The screening as it was before SampleLimitsT, from the parameters, squaring the limits on each
// call: the reference the filters' screening must equal.
template <typename Parameters, typename S>
const Vector3T<S>* referenceScreenFieldSamples(const Parameters& p, const Vector3T<S>& acc, const Vector3T<S>* mag,
                                               bool& accOk, uint16_t& flags, S& acc2, S& mag2) {
    accOk = normWithin<S>(acc, p.minimumAcceleration, p.maximumAcceleration, acc2);
    if (!accOk) flags |= kFlagAccelerometerRejected;
    if (mag == nullptr) {
        flags |= kFlagMagnetometerAbsent;
        return nullptr;
    }
    if (!normWithin<S>(*mag, p.minimumMagneticField, p.maximumMagneticField, mag2)) {
        flags |= kFlagMagnetometerRejected;
        return nullptr;
    }
    return mag;
}

template <typename Parameters, typename S>
bool referenceScreenMotionSamples(const Parameters& p, const Vector3T<S>& gyr, S dt, uint16_t& flags) {
    const bool dtOk = timeStepValid<S>(dt, p.maximumTimeStep);
    const bool gyrOk = squaredNormAtMost<S>(gyr, S(p.maximumAngularRate) * S(p.maximumAngularRate));
    if (!dtOk) flags |= kFlagTimeStepRejected;
    if (!gyrOk) flags |= kFlagGyroscopeRejected;
    return dtOk && gyrOk;
}
}  // namespace


using namespace strapdown;
using namespace strapdown_test;

namespace {

// The limits the screening reads, as each filter's parameter struct names them.
struct Limits {
    float minimumAcceleration = 4.0f, maximumAcceleration = 16.0f;
    float minimumMagneticField = 10.0f, maximumMagneticField = 100.0f;
    float maximumAngularRate = 30.0f, maximumTimeStep = 0.1f;
};

template <typename S> S fromBits(uint64_t bits) {
    S x;
    if (sizeof(S) == 4) {
        const uint32_t b = uint32_t(bits);
        std::memcpy(&x, &b, 4);
    } else {
        std::memcpy(&x, &bits, 8);
    }
    return x;
}

}  // namespace

TEST_CASE("the finite bit test is std::isfinite, on every class of float and double") {
    std::mt19937_64 rng(42);
    for (int i = 0; i < 200000; ++i) {
        const uint64_t bits = rng();
        const float f = fromBits<float>(bits);
        const double d = fromBits<double>(bits);
        REQUIRE(isFiniteValue(f) == std::isfinite(f));
        REQUIRE(isFiniteValue(d) == std::isfinite(d));
    }
    for (float f : {0.0f, -0.0f, 1e-45f, std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                    std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                    std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::signaling_NaN()})
        CHECK(isFiniteValue(f) == std::isfinite(f));
    // Through an unaligned copy as well (the value is taken by value, never read through a pointer).
    alignas(8) unsigned char buffer[16] = {};
    const float unaligned = 3.5f;
    std::memcpy(buffer + 1, &unaligned, 4);
    float back;
    std::memcpy(&back, buffer + 1, 4);
    CHECK(isFiniteValue(back));
}

TEST_CASE("the sign tests on the bits are the comparisons with zero, for every value but NaN") {
    std::mt19937_64 rng(7);
    int tested = 0;
    for (int i = 0; i < 400000; ++i) {
        const uint64_t bits = rng();
        const float f = fromBits<float>(bits);
        const double d = fromBits<double>(bits);
        if (!std::isnan(f)) {
            REQUIRE(positiveValue(f) == (f > 0.0f));
            REQUIRE(notNegativeValue(f) == (f >= 0.0f));
            ++tested;
        }
        if (!std::isnan(d)) {
            REQUIRE(positiveValue(d) == (d > 0.0));
            REQUIRE(notNegativeValue(d) == (d >= 0.0));
        }
    }
    CHECK(tested > 390000);
    const float inf = std::numeric_limits<float>::infinity(), tiny = std::numeric_limits<float>::denorm_min();
    for (float f : {0.0f, -0.0f, tiny, -tiny, 1.0f, -1.0f, inf, -inf, std::numeric_limits<float>::max(),
                    -std::numeric_limits<float>::max()}) {
        CHECK(positiveValue(f) == (f > 0.0f));
        CHECK(notNegativeValue(f) == (f >= 0.0f));
        CHECK(positiveValue(double(f)) == (double(f) > 0.0));
        CHECK(notNegativeValue(double(f)) == (double(f) >= 0.0));
    }
}

TEST_CASE("exceedsNonNegative and smallerNonNegative are a > b and std::min for b >= +0, every a but NaN") {
    std::mt19937_64 rng(8);
    int tested = 0;
    for (int i = 0; i < 400000; ++i) {
        const float a = fromBits<float>(rng()), b = std::abs(fromBits<float>(rng()));
        const double ad = fromBits<double>(rng()), bd = std::abs(fromBits<double>(rng()));
        if (!std::isnan(a) && !std::isnan(b)) {
            REQUIRE(exceedsNonNegative(a, b) == (a > b));
            if (a >= 0.0f) REQUIRE(smallerNonNegative(a, b) == std::min(a, b));
            ++tested;
        }
        if (!std::isnan(ad) && !std::isnan(bd)) REQUIRE(exceedsNonNegative(ad, bd) == (ad > bd));
    }
    CHECK(tested > 390000);
    // Near values, where a wrong order of the bits would show: neighbours, zeros, the limits.
    const float inf = std::numeric_limits<float>::infinity(), tiny = std::numeric_limits<float>::denorm_min();
    for (float a : {0.0f, -0.0f, tiny, -tiny, 1.0f, std::nextafter(1.0f, 2.0f), std::nextafter(1.0f, 0.0f), -1.0f, inf, -inf})
        for (float b : {0.0f, tiny, 1.0f, std::nextafter(1.0f, 2.0f), std::nextafter(1.0f, 0.0f), inf}) {
            CHECK(exceedsNonNegative(a, b) == (a > b));
            CHECK(exceedsNonNegative(double(a), double(b)) == (double(a) > double(b)));
            if (a >= 0.0f) CHECK(smallerNonNegative(a, b) == std::min(a, b));
        }
}

TEST_CASE("the time step test is finite, positive and not above the limit") {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    for (float dt : {0.01f, 0.1f, 0.1000001f, 0.0f, -0.0f, -0.01f, 1e-30f, inf, -inf, nan})
        for (float maximum : {0.1f, 0.0f, -1.0f, inf, nan})
            CHECK(timeStepValid(dt, maximum) == (std::isfinite(dt) && dt > 0.0f && dt <= maximum));
}

TEST_CASE("screening with the limits squared once decides as screening from the parameters") {
    const Limits p;
    const SampleLimitsT<float> limits(p);
    std::mt19937 rng(3);
    std::normal_distribution<double> n(0.0, 1.0);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    for (int i = 0; i < 100000; ++i) {
        // Lengths spread over the limits (and exactly on them now and then), a non-finite value sometimes.
        const auto vec = [&](double scale) {
            Vector3T<float> v = (Vec3(n(rng), n(rng), n(rng)).normalized() * scale * 2 * u(rng)).cast<float>();
            if (i % 97 == 0) v(i % 3) = i % 2 ? nan : inf;
            return v;
        };
        const Vector3T<float> acc = i % 89 == 0 ? Vector3T<float>(0, 0, 16.0f) : vec(10.0);
        const Vector3T<float> mag = i % 83 == 0 ? Vector3T<float>(10.0f, 0, 0) : vec(55.0);
        const Vector3T<float> gyr = vec(30.0);
        const float dt = i % 5 == 0 ? float(0.2 * u(rng) - 0.05) : 0.01f;
        const Vector3T<float>* magPointer = i % 11 == 0 ? nullptr : &mag;
        bool accOkA = false, accOkB = false;
        uint16_t flagsA = 0, flagsB = 0;
        float acc2A = -1, mag2A = -1, acc2B = -1, mag2B = -1;
        const Vector3T<float>* usedA = referenceScreenFieldSamples(p, acc, magPointer, accOkA, flagsA, acc2A, mag2A);
        const Vector3T<float>* usedB = screenFieldSamples(limits, acc, magPointer, accOkB, flagsB, acc2B, mag2B);
        REQUIRE(usedA == usedB);
        REQUIRE(accOkA == accOkB);
        if (accOkA) REQUIRE(acc2A == acc2B);
        if (usedA != nullptr) REQUIRE(mag2A == mag2B);
        REQUIRE(referenceScreenMotionSamples(p, gyr, dt, flagsA) == screenMotionSamples(limits, gyr, dt, flagsB));
        REQUIRE(flagsA == flagsB);
        // And the textbook test itself: finite, minimum ≤ |v| ≤ maximum, in double.
        const bool finite = std::isfinite(acc(0)) && std::isfinite(acc(1)) && std::isfinite(acc(2));
        const double norm = acc.cast<double>().norm();
        if (finite && std::abs(norm - 4.0) > 1e-5 && std::abs(norm - 16.0) > 1e-5)
            REQUIRE(accOkA == (norm >= 4.0 && norm <= 16.0));
        const bool gyrFinite = std::isfinite(gyr(0)) && std::isfinite(gyr(1)) && std::isfinite(gyr(2));
        bool gyrOk = screenMotionSamples(limits, gyr, 0.01f, flagsB);
        if (std::abs(gyr.cast<double>().norm() - 30.0) > 1e-4 || !gyrFinite)
            REQUIRE(gyrOk == (gyrFinite && gyr.cast<double>().norm() <= 30.0));
    }
}
