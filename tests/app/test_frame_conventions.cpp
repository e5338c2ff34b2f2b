#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "protocol/frame_conventions.hpp"

using namespace strapdown;

TEST_CASE("q_NED,FRD written out equals the product q_NED<-ENU * q_EB * q_FLU<-FRD it expands") {
    std::mt19937 random(14);
    std::normal_distribution<double> normal;
    for (int i = 0; i < 10000; ++i) {
        Vector4T<double> q(normal(random), normal(random), normal(random), normal(random));
        q /= q.norm();
        const Vector4T<double> expanded = toNedFrd<double>(q), products = toNedFrdByProducts<double>(q);
        for (int k = 0; k < 4; ++k) REQUIRE(expanded(k) == doctest::Approx(products(k)).scale(1).epsilon(1e-15));
        const Vector4T<float> qf = q.cast<float>();
        const Vector4T<float> expandedFloat = toNedFrd<float>(qf), productsFloat = toNedFrdByProducts<float>(qf);
        for (int k = 0; k < 4; ++k) REQUIRE(std::abs(expandedFloat(k) - productsFloat(k)) <= 3e-7f);
    }
    // The identity (board level, x east: ENU's own axes) is, in NED/FRD, a yaw of 90°.
    const Vector4T<double> level = toNedFrd<double>(Vector4T<double>(1, 0, 0, 0));
    CHECK(level(0) == doctest::Approx(-std::sqrt(0.5)));
    CHECK(level(3) == doctest::Approx(-std::sqrt(0.5)));
    CHECK(level(1) == 0.0);
    CHECK(level(2) == 0.0);
}
