#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "core/quaternion.hpp"
#include "test_support.hpp"

using namespace strapdown;
using namespace strapdown_test;

TEST_CASE("quaternion product is Hamilton's: i j = k, and rotate() agrees with q v q*") {
    const Vec4 i(0, 1, 0, 0), j(0, 0, 1, 0), k(0, 0, 0, 1);
    CHECK((quat::multiply<double>(i, j) - k).norm() == doctest::Approx(0.0));
    CHECK((quat::multiply<double>(j, i) + k).norm() == doctest::Approx(0.0));

    const Vec4 q = quat::fromAxisAngle<double>(Vec3(1, 2, 3).normalized(), 0.7);
    const Vec3 v(0.3, -1.2, 2.5);
    const Vec4 pure(0, v(0), v(1), v(2));
    const Vec4 rotated = quat::multiply<double>(quat::multiply<double>(q, pure), quat::conjugate<double>(q));
    CHECK((rotated.tail<3>() - quat::rotate<double>(q, v)).norm() < 1e-12);
}

// The Hamilton product as the textbook writes it, the reference of quat::multiply's loop form.
static Eigen::Vector4f textbookProduct(const Eigen::Vector4f& p, const Eigen::Vector4f& q) {
    return Eigen::Vector4f(p(0) * q(0) - p(1) * q(1) - p(2) * q(2) - p(3) * q(3),
                           p(0) * q(1) + p(1) * q(0) + p(2) * q(3) - p(3) * q(2),
                           p(0) * q(2) - p(1) * q(3) + p(2) * q(0) + p(3) * q(1),
                           p(0) * q(3) + p(1) * q(2) - p(2) * q(1) + p(3) * q(0));
}

TEST_CASE("quat::multiply's loop (q index i xor j, sign table) is the written-out product, bit for bit") {
    Noise noise(5);
    for (int n = 0; n < 2000; ++n) {
        const Vec3 a = noise.vec(1.0), b = noise.vec(1.0);
        Eigen::Vector4f p = Vec4(noise.vec(1.0)(0), a(0), a(1), a(2)).cast<float>();
        const Eigen::Vector4f q = Vec4(noise.vec(1.0)(1), b(0), b(1), b(2)).cast<float>();
        if (n % 2) p(0) = 1.0f;  // the unit-scalar path: 1 · x is x
        const Eigen::Vector4f loop = quat::multiply<float>(p, q), written = textbookProduct(p, q);
        for (int k = 0; k < 4; ++k) CHECK(std::memcmp(&loop(k), &written(k), sizeof(float)) == 0);
    }
}

TEST_CASE("toRotationMatrix's loop over the cyclic (i, j, k) is its nine entries written out, bit for bit") {
    Noise noise(9);
    for (int n = 0; n < 2000; ++n) {
        const Vec3 v = noise.vec(1.0);
        const Eigen::Vector4f q = Vec4(noise.vec(1.0)(0), v(0), v(1), v(2)).normalized().cast<float>();
        const float w = q(0), x = q(1), y = q(2), z = q(3);
        const float tx = x + x, ty = y + y, tz = z + z;  // the written-out form, doubled components first
        const float xx = tx * x, yy = ty * y, zz = tz * z, xy = tx * y, xz = tx * z, yz = ty * z;
        const float wx = w * tx, wy = w * ty, wz = w * tz;
        Eigen::Matrix3f written;
        written << 1 - (yy + zz), xy - wz, xz + wy,
                   xy + wz, 1 - (xx + zz), yz - wx,
                   xz - wy, yz + wx, 1 - (xx + yy);
        const Eigen::Matrix3f loop = quat::toRotationMatrix<float>(q);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) CHECK(std::memcmp(&loop(i, j), &written(i, j), sizeof(float)) == 0);
    }
}

TEST_CASE("toEulerZYX's loop over roll and yaw is the written-out angles, bit for bit") {
    Noise noise(11);
    for (int n = 0; n < 2000; ++n) {
        const Vec3 v = noise.vec(1.0);
        Eigen::Vector4f q = Vec4(noise.vec(1.0)(0), v(0), v(1), v(2)).normalized().cast<float>();
        if (n % 50 == 0) q = Eigen::Vector4f(0.5f, 0.5f, 0.5f, 0.5f);  // near gimbal lock: the clamp
        const float w = q(0), x = q(1), y = q(2), z = q(3);
        const float roll = std::atan2(2.0f * (w * x + y * z), 1.0f - 2.0f * (x * x + y * y));
        float sinPitch = 2.0f * (w * y - z * x);
        if (sinPitch > 1.0f) sinPitch = 1.0f;
        if (sinPitch < -1.0f) sinPitch = -1.0f;
        const float written[3] = {roll, std::asin(sinPitch), std::atan2(2.0f * (w * z + x * y), 1.0f - 2.0f * (y * y + z * z))};
        const Eigen::Vector3f loop = quat::toEulerZYX<float>(q);
        for (int k = 0; k < 3; ++k) CHECK(std::memcmp(&loop(k), &written[k], sizeof(float)) == 0);
    }
}

TEST_CASE("a quarter turn about z takes body x (east) to north") {
    const Vec4 q = quat::fromAxisAngle<double>(Vec3::UnitZ(), kPi / 2);
    CHECK((quat::rotate<double>(q, Vec3::UnitX()) - Vec3::UnitY()).norm() < 1e-12);
}

TEST_CASE("left and right product matrices") {
    const Vec4 p = Vec4(0.1, -0.4, 0.8, 0.2).normalized();
    const Vec4 q = Vec4(-0.7, 0.1, 0.3, 0.6).normalized();
    const Vec4 pq = quat::multiply<double>(p, q);
    CHECK((quat::leftMatrix<double>(p) * q - pq).norm() < 1e-12);
    CHECK((quat::rightMatrix<double>(q) * p - pq).norm() < 1e-12);
}

TEST_CASE("Euler angles round-trip and have the documented meaning") {
    const double roll = 0.3, pitch = -0.5, yaw = 2.0;
    const Vec4 q = quat::fromEulerZYX<double>(roll, pitch, yaw);
    const Vec3 e = quat::toEulerZYX<double>(q);
    CHECK(e(0) == doctest::Approx(roll));
    CHECK(e(1) == doctest::Approx(pitch));
    CHECK(e(2) == doctest::Approx(yaw));
    // Yaw alone, counter-clockwise from east: body x points at heading angle yaw in the EN plane.
    const Vec3 x = quat::rotate<double>(quat::fromEulerZYX<double>(0, 0, yaw), Vec3::UnitX());
    CHECK(std::atan2(x(1), x(0)) == doctest::Approx(yaw));
}

TEST_CASE("rotation vector exponential for tiny and large angles stays unit") {
    for (double a : {0.0, 1e-9, 1e-7, 1e-3, 0.5, 1.3}) {  // |θ| = 2.29 a < π
        const Vec4 q = quat::fromRotationVector<double>(Vec3(a, -2 * a, 0.5 * a));
        CHECK(q.norm() == doctest::Approx(1.0).epsilon(1e-14));
        CHECK(quat::angle<double>(q) == doctest::Approx(a * std::sqrt(1 + 4 + 0.25)).epsilon(1e-9));
    }
}

TEST_CASE("the step helpers: R(q) bit-identical to the textbook form, rotation without R, normalisation without sqrt") {
    const Eigen::Vector4f q = quat::fromAxisAngle<float>(Eigen::Vector3f(0.3f, -1.0f, 0.6f).normalized(), 2.1f);
    const float w = q(0), x = q(1), y = q(2), z = q(3);
    Eigen::Matrix3f textbook;  // the form toRotationMatrix had before it doubled the components first
    textbook << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
    const Eigen::Matrix3f r = quat::toRotationMatrix<float>(q);
    for (int i = 0; i < 3; ++i)
        // Equal bits without fused multiply-adds (doubling is exact); an FMA-contracting compiler
        // (aarch64) may round the two forms differently, by an ulp.
        for (int j = 0; j < 3; ++j) CHECK(std::abs(r(i, j) - textbook(i, j)) <= 2e-7f);

    const Vec4 qd = quat::fromAxisAngle<double>(Vec3(1, 2, 3).normalized(), 0.7);
    const Vec3 v(0.3, -1.2, 2.5);
    CHECK((quat::rotateByUnit<double>(qd, v) - quat::rotate<double>(qd, v)).norm() < 1e-12);

    const Vec4 nearUnit = qd * (1.0 + 4e-6);  // |q|² − 1 = 8e-6: the series branch
    CHECK(std::abs(quat::normalisedNearUnit<double>(nearUnit).norm() - 1.0) < 1e-14);
    const Vec4 far = qd * 3.0;  // the square-root branch
    CHECK(std::abs(quat::normalisedNearUnit<double>(far).norm() - 1.0) < 1e-15);

    const Vec3 theta(0.004, -0.003, 0.005);  // |θ| < 0.01 rad: the series, unit without normalising
    const Vec4 e = quat::fromRotationVectorUnnormalised<double>(theta);
    CHECK(std::abs(e.norm() - 1.0) < 1e-12);
    CHECK((e - quat::fromRotationVector<double>(theta)).norm() < 1e-12);
}

TEST_CASE("twice and half are x + x and x * 0.5, bit for bit, over the whole float range") {
    const float inf = std::numeric_limits<float>::infinity();
    const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 1e-45f, -1e-45f, 1.1754942e-38f, 1.17549435e-38f, 2.3509887e-38f,
                             -2.3509887e-38f, 3.4028235e38f, 1.7014117e38f, 1.7014118e38f, -3.4028235e38f, inf, -inf};
    auto bits = [](float v) {
        uint32_t b;
        std::memcpy(&b, &v, 4);
        return b;
    };
    for (float x : special) {
        CHECK(bits(twice(x)) == bits(x + x));
        CHECK(bits(half(x)) == bits(x * 0.5f));
    }
    CHECK(std::isnan(twice(std::numeric_limits<float>::quiet_NaN())));
    CHECK(std::isnan(half(std::numeric_limits<float>::quiet_NaN())));
    // Every exponent, with a spread of mantissas and both signs.
    int checked = 0;
    for (uint32_t exponent = 0; exponent < 255; ++exponent)
        for (uint32_t mantissa : {0u, 1u, 0x2aaaaau, 0x400000u, 0x7fffffu})
            for (uint32_t sign : {0u, 0x80000000u}) {
                const uint32_t b = sign | (exponent << 23) | mantissa;
                float x;
                std::memcpy(&x, &b, 4);
                CHECK(bits(twice(x)) == bits(x + x));
                CHECK(bits(half(x)) == bits(x * 0.5f));
                ++checked;
            }
    CHECK(checked == 255 * 10);
    CHECK(twice(0.75) == 1.5);
    CHECK(half(0.75) == 0.375);
}

TEST_CASE("multiplyUnitScalar is multiply with the scalar part 1, bit for bit; normalisedNearUnit's short branch") {
    Noise noise(77);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 vd = noise.vec(1e-4), qv = noise.vec(1.0);
        const Eigen::Vector3f v = vd.cast<float>();
        const Eigen::Vector4f q = Vec4(0.5, qv(0), qv(1), qv(2)).normalized().cast<float>();
        const Eigen::Vector4f a = quat::multiplyUnitScalar<float>(v, q);
        const Eigen::Vector4f b = quat::multiply<float>(Eigen::Vector4f(1.0f, v(0), v(1), v(2)), q);
        for (int k = 0; k < 4; ++k) CHECK(a(k) == b(k));
        // A product of unit quaternions, a few ε from unit: the first-order branch, unit to rounding.
        const Eigen::Vector4f n = quat::normalisedNearUnit<float>(a);
        CHECK(std::abs(n.cast<double>().norm() - 1.0) < 2e-7);
        CHECK((n.cast<double>() - a.cast<double>().normalized()).norm() < 2e-7);
    }
    const Vec4 qd = quat::fromAxisAngle<double>(Vec3(1, 2, 3).normalized(), 0.7);
    const Vec4 slightly = qd * (1.0 + 1e-15);  // |e| < 256 ε: 1 − e/2
    CHECK(std::abs(quat::normalisedNearUnit<double>(slightly).norm() - 1.0) < 1e-15);
    const Eigen::Vector4f unit(0.0f, 0.0f, -1.0f, 0.0f);  // |q|² = 1 exactly: the factor is 1, q is kept
    CHECK(quat::normalisedNearUnit<float>(unit) == unit);
}

TEST_CASE("normalisedNearUnit with |q|² given is the one-argument form, bit for bit, on each of its branches") {
    Noise noise(78);
    for (int i = 0; i < 3000; ++i) {
        const Vec3 qv = noise.vec(1.0);
        // Scaled off unit by up to ~1e-2: the 1 − e/2 branch, the series (|e| < 1e-5) and the square root.
        const double offset = std::pow(10.0, -8.0 + 6.0 * (i % 100) / 100.0) * (i % 2 ? 1 : -1);
        const Eigen::Vector4f q = (Vec4(0.5, qv(0), qv(1), qv(2)).normalized() * (1.0 + offset)).cast<float>();
        const Eigen::Vector4f one = quat::normalisedNearUnit<float>(q);
        const Eigen::Vector4f given = quat::normalisedNearUnit<float>(q, quat::squaredNorm4<float>(q));
        for (int k = 0; k < 4; ++k) REQUIRE(one(k) == given(k));
        // And q/|q| to float rounding on every branch (the AQUA-KF's correction takes it for that).
        CHECK((given.cast<double>() - q.cast<double>().normalized()).norm() < 3e-7);
    }
}

TEST_CASE("fromRotationVectorUnnormalised's series equal the exact rotation up to 0.1 rad, unit to rounding") {
    for (double angle : {1e-6, 0.003, 0.0099, 0.0101, 0.03, 0.06, 0.0999, 0.1001, 0.5}) {
        const Vec3 theta = Vec3(0.48, -0.6, 0.64) * angle;  // a unit direction
        const Vec4 series = quat::fromRotationVectorUnnormalised<double>(theta);
        const Vec4 exact = quat::fromAxisAngle<double>(Vec3(0.48, -0.6, 0.64), angle);
        CHECK((series - exact).norm() < (angle < 0.01 ? 1e-13 : 1e-15));  // the short series: to 1e-12 and better
        const Eigen::Vector4f seriesF = quat::fromRotationVectorUnnormalised<float>(theta.cast<float>());
        CHECK((seriesF.cast<double>() - exact).norm() < 1.2e-7);
        CHECK(std::abs(seriesF.cast<double>().norm() - 1.0) < 1.2e-7);
    }
}

TEST_CASE("magnitudeBelow is |x| < limit, for float by the bits") {
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    for (float limit : {2.44140625e-4f, 3.0517578e-5f, 1.0f, 1e-40f})
        for (float x : {0.0f, -0.0f, 1e-45f, 1e-40f, 3e-5f, -3e-5f, 2.44e-4f, -2.45e-4f, 2.44140625e-4f, -2.44140625e-4f,
                        0.5f, -1.0f, 1.0f, 3e38f, inf, -inf}) {
            CHECK(magnitudeBelow(x, limit) == (std::abs(x) < limit));
            CHECK(magnitudeBelow(double(x), double(limit)) == (std::abs(x) < limit));
        }
    CHECK_FALSE(magnitudeBelow(nan, 1.0f));
    CHECK_FALSE(magnitudeBelow(-nan, 1.0f));
}

TEST_CASE("sameBits is a == b for values neither NaN nor zero, for float by the bits") {
    const float inf = std::numeric_limits<float>::infinity();
    const float values[] = {1e-45f, -1e-45f, 1e-40f, 0.5f, 1.0f, -1.0f, 0.99999994f, 1.0000001f, 0.01f, 3e38f, inf, -inf};
    for (float a : values)
        for (float b : values) {
            CHECK(sameBits(a, b) == (a == b));
            CHECK(sameBits(double(a), double(b)) == (a == b));
        }
}

// quat::normalised, the core's one exact normalisation (AQUA's attitudes, the MEKF's first one),
// against the written-out q / √(q_0² + q_1² + q_2² + q_3²): the same operations, bit for bit.
template <typename S> static void checkNormalisedIsWrittenOut(uint32_t seed) {
    Noise noise(seed);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 v = noise.vec(3.0);
        const Vector4T<S> q(S(noise.vec(2.0)(0)), S(v(0)), S(v(1)), S(v(2)));
        const S norm = std::sqrt(q(0) * q(0) + q(1) * q(1) + q(2) * q(2) + q(3) * q(3));
        const Vector4T<S> unit = quat::normalised<S>(q);
        for (int k = 0; k < 4; ++k) CHECK(unit(k) == q(k) / norm);
        CHECK(quat::squaredNorm4<S>(q) == q(0) * q(0) + q(1) * q(1) + q(2) * q(2) + q(3) * q(3));
    }
}

TEST_CASE("quat::normalised is q / |q| written out, bit for bit") {
    checkNormalisedIsWrittenOut<float>(5);
    checkNormalisedIsWrittenOut<double>(6);
}

// Beyond the series (|θ|² ≥ 1e-2) fromRotationVectorUnnormalised is fromAxisAngle(θ / |θ|, |θ|),
// bit for bit (its loop takes the same operations).
template <typename S> static void checkExactRotationIsAxisAngle(uint32_t seed) {
    Noise noise(seed);
    for (int i = 0; i < 1000; ++i) {
        const Vector3T<S> theta = noise.vec(1.0).cast<S>();
        const S angle2 = squaredNorm3(theta);
        if (angle2 < S(1e-2)) continue;
        const S angle = std::sqrt(angle2);
        const Vector4T<S> expected = quat::fromAxisAngle<S>(theta / angle, angle);
        const Vector4T<S> got = quat::fromRotationVectorUnnormalised<S>(theta, angle2);
        for (int k = 0; k < 4; ++k) CHECK(got(k) == expected(k));
    }
}

TEST_CASE("fromRotationVectorUnnormalised beyond its series is fromAxisAngle, bit for bit") {
    checkExactRotationIsAxisAngle<float>(7);
    checkExactRotationIsAxisAngle<double>(8);
}

// Within the series, the two forms written out (quaternion.hpp computes both through one nested
// form, the shorter one with its last coefficients zero): bit for bit, over |θ| from 1e-6 to 0.1 rad.
template <typename S> static void checkSeriesAreWrittenOut(uint32_t seed) {
    Noise noise(seed);
    int shorter = 0, longer = 0;
    for (int i = 0; i < 4000; ++i) {
        const double length = std::pow(10.0, -6.0 + 5.0 * (i % 1000) / 1000.0);  // 1e-6 … 0.1 rad
        const Vec3 direction = noise.vec(1.0);
        if (!(direction.norm() > 1e-3)) continue;
        const Vector3T<S> theta = (direction.normalized() * length).cast<S>();
        const S angle2 = squaredNorm3(theta);
        if (!(angle2 < S(1e-2))) continue;
        S w, k;
        if (angle2 < S(1e-4)) {
            w = S(1) - angle2 * (S(1) / S(8) - angle2 * (S(1) / S(384)));
            k = S(0.5) - angle2 * (S(1) / S(48));
            ++shorter;
        } else {
            w = S(1) - angle2 * (S(1) / S(8) - angle2 * (S(1) / S(384) - angle2 * (S(1) / S(46080))));
            k = S(0.5) - angle2 * (S(1) / S(48) - angle2 * (S(1) / S(3840) - angle2 * (S(1) / S(645120))));
            ++longer;
        }
        const Vector4T<S> got = quat::fromRotationVectorUnnormalised<S>(theta, angle2);
        CHECK(got(0) == w);
        for (int j = 0; j < 3; ++j) CHECK(got(1 + j) == theta(j) * k);
    }
    CHECK(shorter > 1000);
    CHECK(longer > 500);
}

TEST_CASE("fromRotationVectorUnnormalised's two series are the written-out forms, bit for bit") {
    checkSeriesAreWrittenOut<float>(9);
    checkSeriesAreWrittenOut<double>(10);
}
