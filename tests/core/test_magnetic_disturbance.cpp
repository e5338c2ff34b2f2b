#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/low_pass.hpp"
#include "core/magnetic_disturbance.hpp"
#include "test_support.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {

// The weighting as written before issue 13 (cos(dip) by a square root, the dip change divided by it,
// then squared; the norms of `up` and m taken here): the reference for the current form, which
// enters (δ sin dip)² / cos² dip without the root and takes |up|², |m|² from the caller.
template <typename S> struct ReferenceWeighting {
    S inverseNorm2, inverseDip2, timeConstant;
    S normReference = 0, sinDipReference = 0, alpha = 0, alphaDt = -1, d = 0;
    bool valid = false;
    explicit ReferenceWeighting(const MagneticDisturbanceParameters& p)
        : inverseNorm2(S(1) / (S(p.normDeviationScale) * S(p.normDeviationScale))),
          inverseDip2(S(1) / (S(p.dipDeviationScale) * S(p.dipDeviationScale))), timeConstant(p.referenceTimeConstant) {}
    S update(const Vector3T<S>& up, const Vector3T<S>& mag, S dt, bool& disturbed) {
        const S norm = mag.norm(), sinDip = -mag.dot(up) / (norm * up.norm());
        disturbed = false;
        if (!valid) {
            normReference = norm, sinDipReference = sinDip, valid = true;
            return 1;
        }
        const S dn = norm - normReference, dSinDip = sinDip - sinDipReference;
        const S cosDip = std::sqrt(std::max(S(1) - sinDip * sinDip, S(1e-4)));
        const S dDip = dSinDip / cosDip;
        d = dn * dn * inverseNorm2 + dDip * dDip * inverseDip2;
        const S factor = (S(1) + d) * (S(1) + d);
        disturbed = d > S(1);
        // α as the weighting forms it (low_pass.hpp, held to exp() by its own test)
        if (dt != alphaDt) alpha = lowPassCoefficient<S>(dt * (S(1) / timeConstant)), alphaDt = dt;
        normReference += alpha / factor * dn;
        sinDipReference += alpha / factor * dSinDip;
        return factor;
    }
};

// A field that wanders, jumps (a magnet passing) and dips to the vertical (cos dip at its floor).
template <typename S> void checkAgainstReference(unsigned seed, double tolerance) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    const MagneticDisturbanceParameters parameters;
    MagneticDisturbanceT<S> weighting(parameters);
    ReferenceWeighting<S> reference(parameters);
    int disturbed = 0, floored = 0;
    for (int i = 0; i < 50000; ++i) {
        const Vec3 up = Vec3(0.2 * n(rng), 0.2 * n(rng), 9.8) + Vec3(n(rng), n(rng), n(rng)) * (i % 5 == 0 ? 3.0 : 0.1);
        Vec3 mag = earthField() + Vec3(n(rng), n(rng), n(rng)) * 0.5;
        if (i % 50 < 5) mag += Vec3(n(rng), n(rng), n(rng)) * 30.0;                         // a magnet
        if (i % 500 < 3) mag = -up.normalized() * 50.0 + Vec3(n(rng), n(rng), n(rng)) * 0.01;  // field along up
        const double dt = i % 101 == 0 ? 0.011 : 0.01;
        bool flagged = false, flaggedReference = false;
        const Vector3T<S> upS = up.cast<S>(), magS = mag.cast<S>();
        // Alternately through both entries: the norms taken here, or given (the same values).
        const S factor = i % 2 ? weighting.update(upS, magS, S(dt), flagged)
                               : weighting.update(upS, upS.squaredNorm(), magS, magS.squaredNorm(), S(dt), flagged);
        const S expected = reference.update(upS, magS, S(dt), flaggedReference);
        REQUIRE(double(factor) == doctest::Approx(double(expected)).epsilon(tolerance));
        // The flag alike, but where d is 1 to the precision (the two forms round differently).
        if (std::abs(double(reference.d) - 1) > tolerance) REQUIRE(flagged == flaggedReference);
        REQUIRE(double(weighting.normReference()) == doctest::Approx(reference.normReference).epsilon(tolerance));
        REQUIRE(double(weighting.sinDipReference()) == doctest::Approx(reference.sinDipReference).epsilon(tolerance).scale(1.0));
        disturbed += flagged;
        const double sinDip = -mag.dot(up) / (mag.norm() * up.norm());
        floored += 1 - sinDip * sinDip < 1e-4;
    }
    CHECK(disturbed > 2000);
    CHECK(floored > 50);
}

}  // namespace

TEST_CASE("the disturbance weighting without the square root of cos² dip equals its previous form") {
    checkAgainstReference<double>(5, 1e-11);
    checkAgainstReference<float>(6, 2e-5);  // a few float roundings, carried by the references
}

TEST_CASE("the weighting for a unit up and a known |m| is the general one's") {
    std::mt19937 rng(9);
    std::normal_distribution<double> n(0.0, 1.0);
    MagneticDisturbanceT<double> general, unit;
    for (int i = 0; i < 5000; ++i) {
        const Vec3 up = Vec3(0.1 * n(rng), 0.1 * n(rng), 1.0).normalized();
        const Vec3 mag = earthField() + Vec3(n(rng), n(rng), n(rng)) * (i % 10 == 0 ? 20.0 : 0.5);
        bool a = false, b = false;
        const double fa = general.update(up, mag, 0.01, a), fb = unit.updateUnitUp(mag.dot(up), mag.norm(), 0.01, b);
        REQUIRE(fa == doctest::Approx(fb).epsilon(1e-9));  // |up| is 1 to rounding, amplified where d is large
        REQUIRE(a == b);
    }
}

// updateUnitUp with 1/cos² dip as |m|²/|m_h|² (the levelled field's horizontal part) instead of
// 1/(1 − sin² dip): the same to rounding, amplified where d is large and where the dip is steep.
template <typename S> void checkUnitUpAgainstGeneral(unsigned seed, double tolerance) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    MagneticDisturbanceT<S> general, unit;
    int disturbed = 0, floored = 0;
    for (int i = 0; i < 5000; ++i) {
        const Vec3 up = Vec3(0.1 * n(rng), 0.1 * n(rng), 1.0).normalized();
        Vec3 mag = earthField() + Vec3(n(rng), n(rng), n(rng)) * (i % 10 == 0 ? 20.0 : 0.5);
        if (i % 100 == 0) mag = -up * 50.0 + Vec3(n(rng), n(rng), n(rng)) * 0.1;  // within 0.6° of up: cos² at its floor
        const Vector3T<S> upS = up.cast<S>(), magS = mag.cast<S>();
        const S along = magS.dot(upS), mag2 = magS.squaredNorm();
        const S horizontal2 = (magS - along * upS).squaredNorm();  // |m_h|²
        bool a = false, b = false;
        const S fa = general.update(upS, magS, S(0.01), a);
        const S fb = unit.updateUnitUp(along, std::sqrt(mag2), mag2 / horizontal2, S(0.01), b);
        REQUIRE(double(fa) == doctest::Approx(double(fb)).epsilon(tolerance));
        if (std::abs(double(fa) - 4) > 1e3 * tolerance) REQUIRE(a == b);  // d = 1 is factor 4
        REQUIRE(double(general.normReference()) == doctest::Approx(double(unit.normReference())).epsilon(tolerance));
        REQUIRE(double(general.sinDipReference()) == doctest::Approx(double(unit.sinDipReference())).epsilon(tolerance));
        disturbed += a;
        floored += mag2 > 1e4 * horizontal2;
    }
    CHECK(disturbed > 400);
    CHECK(floored > 20);
}

TEST_CASE("the weighting for a unit up, a known |m| and 1/cos² dip from the horizontal field is the general one's") {
    checkUnitUpAgainstGeneral<double>(9, 1e-12);
    checkUnitUpAgainstGeneral<float>(10, 2e-4);
}

TEST_CASE("the weighting is off when both scales are zero, and then leaves the reference alone") {
    MagneticDisturbanceParameters p;
    p.normDeviationScale = 0;
    p.dipDeviationScale = 0;
    MagneticDisturbanceT<float> weighting(p);
    bool disturbed = true;
    CHECK(weighting.update(Vector3T<float>(0, 0, 9.8f), Vector3T<float>(0, 20, -45), 0.01f, disturbed) == 1.0f);
    CHECK_FALSE(disturbed);
    CHECK_FALSE(weighting.referenceValid());
    p.dipDeviationScale = 0.3f;
    weighting.setParameters(p);
    CHECK(weighting.update(Vector3T<float>(0, 0, 9.8f), Vector3T<float>(0, 20, -45), 0.01f, disturbed) == 1.0f);
    CHECK(weighting.referenceValid());
}
