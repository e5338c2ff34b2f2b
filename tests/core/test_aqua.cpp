#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "core/aqua.hpp"
#include "test_support.hpp"

using namespace strapdown;
using namespace strapdown_test;

namespace {

// Central-difference Jacobian of f: R³ → R⁴ at x.
template <typename F> Eigen::Matrix<double, 4, 3> numericJacobian(F f, const Vec3& x, double h) {
    Eigen::Matrix<double, 4, 3> j;
    for (int c = 0; c < 3; ++c) {
        Vec3 xp = x, xm = x;
        xp(c) += h;
        xm(c) -= h;
        j.col(c) = (f(xp) - f(xm)) / (2 * h);
    }
    return j;
}

Vec4 aquaOf(const Vec3& acc, const Vec3& mag) {
    Vec4 q;
    REQUIRE(aqua9D<double>(acc, mag, q) == AquaStatus::Ok);
    return q;
}

}  // namespace

TEST_CASE("AQUA returns the exact attitude of static poses over the whole sphere") {
    int poses = 0;
    for (double roll = -180; roll <= 180; roll += 22.5)
        for (double pitch = -89; pitch <= 89; pitch += 17.8)
            for (double yaw = -180; yaw < 180; yaw += 30) {
                const Vec4 truth = quat::fromEulerZYX<double>(roll * kDeg, pitch * kDeg, yaw * kDeg);
                const Vec4 q = aquaOf(bodyAccelerometer(truth), bodyMagnetometer(truth));
                CHECK(q.norm() == doctest::Approx(1.0).epsilon(1e-12));
                CHECK(attitudeError(q, truth) < 1e-7);
                ++poses;
            }
    CHECK(poses > 1000);
}

TEST_CASE("AQUA at its branch boundaries: a_z = 0, a_z = −1, and the heading branch l_y = 0") {
    // Upside down (a_z = −1 exactly) at several headings.
    for (double yaw : {0.0, 45.0, 90.0, 180.0, -135.0}) {
        const Vec4 truth = quat::fromEulerZYX<double>(kPi, 0.0, yaw * kDeg);
        const Vec3 acc = bodyAccelerometer(truth);
        CHECK(acc(2) == doctest::Approx(-kGravity));
        CHECK(attitudeError(aquaOf(acc, bodyMagnetometer(truth)), truth) < 1e-9);
    }
    // a_z crossing zero (roll ±90°) from both sides gives the same, exact attitude.
    for (double eps : {-1e-9, 0.0, 1e-9}) {
        const Vec4 truth = quat::fromEulerZYX<double>(kPi / 2 + eps, 0.2, 1.0);
        CHECK(attitudeError(aquaOf(bodyAccelerometer(truth), bodyMagnetometer(truth)), truth) < 1e-7);
    }
    // Headings where the levelled field lies on the l_y = 0 boundary (yaw ±90°) and just beside it.
    for (double yaw : {90.0, -90.0, 90.0 + 1e-7, -90.0 - 1e-7, 180.0, -180.0}) {
        const Vec4 truth = quat::fromEulerZYX<double>(0.1, -0.3, yaw * kDeg);
        CHECK(attitudeError(aquaOf(bodyAccelerometer(truth), bodyMagnetometer(truth)), truth) < 1e-7);
    }
}

TEST_CASE("both accelerometer branches rotate the measured specific force onto up") {
    for (double az : {1.0, 0.5, 1e-12, 0.0, -1e-12, -0.5, -1.0}) {
        const double h = std::sqrt(1 - az * az);
        const Vec3 a(0.6 * h, -0.8 * h, az);
        const Vec4 q = accelerometerQuaternion<double>(a);
        CHECK((quat::rotate<double>(q, a) - Vec3::UnitZ()).norm() < 1e-12);
    }
}

TEST_CASE("6D AQUA levels the body but leaves heading to the branch") {
    const Vec4 truth = quat::fromEulerZYX<double>(0.4, -0.2, 1.3);
    Vec4 q;
    REQUIRE(aqua6D<double>(bodyAccelerometer(truth), q) == AquaStatus::Ok);
    const Vec3 upInBody = quat::toRotationMatrix<double>(truth).transpose() * Vec3::UnitZ();
    CHECK((quat::rotate<double>(q, upInBody) - Vec3::UnitZ()).norm() < 1e-12);
}

TEST_CASE("the magnetometer changes heading only, never inclination") {
    const Vec4 truth = quat::fromEulerZYX<double>(0.5, 0.3, -0.7);
    const Vec3 acc = bodyAccelerometer(truth);
    const Vec3 upInBody = acc.normalized();
    for (const Vec3& disturbance : {Vec3(30, 0, 0), Vec3(0, -50, 10), Vec3(5, 5, 80)}) {
        const Vec4 q = aquaOf(acc, bodyMagnetometer(truth) + disturbance);
        CHECK((quat::rotate<double>(q, upInBody) - Vec3::UnitZ()).norm() < 1e-12);
    }
}

TEST_CASE("AQUA Jacobians equal finite differences, on both branches of both factors") {
    int checked = 0;
    for (double roll : {10.0, 80.0, 100.0, 170.0, -120.0})
        for (double yaw : {-150.0, -60.0, 20.0, 100.0}) {
            const Vec4 truth = quat::fromEulerZYX<double>(roll * kDeg, 0.3, yaw * kDeg);
            const Vec3 acc = bodyAccelerometer(truth) + Vec3(0.3, -0.2, 0.1);
            const Vec3 mag = bodyMagnetometer(truth) + Vec3(-2.0, 1.0, 3.0);
            Vec4 q;
            Matrix43T<double> dqda, dqdm;
            REQUIRE(aqua9D<double>(acc, mag, q, &dqda, &dqdm) == AquaStatus::Ok);
            const auto fa = [&](const Vec3& a) {
                Vec4 r;
                aqua9D<double>(a, mag, r);
                return Vec4(r.dot(q) < 0 ? -r : r);
            };
            const auto fm = [&](const Vec3& m) {
                Vec4 r;
                aqua9D<double>(acc, m, r);
                return Vec4(r.dot(q) < 0 ? -r : r);
            };
            const auto na = numericJacobian(fa, acc, 1e-6);
            const auto nm = numericJacobian(fm, mag, 1e-5);
            CHECK((dqda - na).norm() < 1e-7 * (1 + na.norm()));
            CHECK((dqdm - nm).norm() < 1e-7 * (1 + nm.norm()));
            // A radial change of either vector does not move the quaternion.
            CHECK((dqda * acc).norm() < 1e-12);
            CHECK((dqdm * mag).norm() < 1e-12);
            ++checked;
        }
    CHECK(checked == 20);
}

TEST_CASE("AQUA refuses what carries no attitude") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    Vec4 q(7, 7, 7, 7);
    CHECK(aqua9D<double>(Vec3(nan, 0, 9.8), Vec3(0, 20, -40), q) == AquaStatus::AccelerometerInvalid);
    CHECK(aqua9D<double>(Vec3(0, 0, 0), Vec3(0, 20, -40), q) == AquaStatus::AccelerometerInvalid);
    CHECK(aqua6D<double>(Vec3(inf, 0, 0), q) == AquaStatus::AccelerometerInvalid);
    CHECK(q == Vec4(7, 7, 7, 7));  // untouched on failure

    // No heading from a bad field, or from a field parallel to gravity, but the tilt is returned.
    const Vec3 level(0, 0, kGravity);
    CHECK(aqua9D<double>(level, Vec3(0, 0, 0), q) == AquaStatus::MagnetometerInvalid);
    CHECK((quat::rotate<double>(q, Vec3::UnitZ()) - Vec3::UnitZ()).norm() < 1e-12);
    CHECK(aqua9D<double>(level, Vec3(nan, 1, 1), q) == AquaStatus::MagnetometerInvalid);
    CHECK(aqua9D<double>(level, Vec3(0.0001, 0, -50), q) == AquaStatus::MagnetometerInvalid);
    CHECK(aqua9D<double>(level, Vec3(1.0, 0, -50), q) == AquaStatus::Ok);  // 1.1°: still a heading
}

TEST_CASE("AQUA in float agrees with double") {
    const Vec4 truth = quat::fromEulerZYX<double>(2.5, -0.4, 0.9);
    const Vec3 acc = bodyAccelerometer(truth), mag = bodyMagnetometer(truth);
    Vector4T<float> qf;
    REQUIRE(aqua9D<float>(acc.cast<float>(), mag.cast<float>(), qf) == AquaStatus::Ok);
    CHECK(attitudeError(qf.cast<double>(), truth) < 1e-5);
}

namespace {

// e ⊗ q for the earth axis e (east, north, up as pure quaternions): the tangent direction at q of
// an earth-frame rotation about e, exp(E e / 2) ⊗ q ≈ q + ½ E (e ⊗ q).
Vec4 earthTangent(int axis, const Vec4& q) {
    Vec4 e = Vec4::Zero();
    e(1 + axis) = 1;
    return quat::multiply<double>(e, q);
}

}  // namespace

TEST_CASE("aquaUnnormalised is aqua9D up to a positive scale, with the levelled field it reports") {
    Noise noise(7);
    for (int i = 0; i < 2000; ++i) {
        const Vec3 acc = noise.vec(5.0), mag = noise.vec(30.0);
        AquaSolutionT<double> s;
        Vec4 q;
        const AquaStatus status = aquaUnnormalised<double>(acc, mag, s);
        REQUIRE(aqua9D<double>(acc, mag, q) == status);
        if (status != AquaStatus::Ok) continue;
        CHECK((s.q / s.q.norm() - q).norm() < 1e-12);
        // R(q) maps â to up and the field into the north-up plane, north positive.
        const Vec3 field = quat::toRotationMatrix<double>(q) * mag;
        const double scale = s.accelerometerScale;
        CHECK(std::abs(field(0)) < 1e-9 * mag.norm());
        CHECK(field(1) * scale == doctest::Approx(s.levelledFieldHorizontal).epsilon(1e-10));
        CHECK(field(2) * scale == doctest::Approx(s.levelledFieldVertical).epsilon(1e-10).scale(field.norm() * scale));
    }
}

// What the AQUA Kalman filter reads off the solution instead of computing it again: |q|² from the
// factors (2 G h_max |q_acc'|², aqua.hpp) and |a| (the square root AQUA took); and the field test in
// the form without |m|², |l'_h|² > r²/(1 − r²) l'_z², deciding as the ratio test |l'_h| > r |l'| does
// (l' = |q_acc'|² R(q_acc) m, so |l'| = |q_acc'|² |m|) on fields just inside and just outside it.
TEST_CASE("aquaUnnormalised's |q|² and |a| are those of its result, and its field test is the ratio test") {
    Noise noise(17);
    int branches[2] = {0, 0};  // a_z < 0, a_z ≥ 0
    for (int i = 0; i < 4000; ++i) {
        const Vec3 acc = noise.vec(5.0), mag = noise.vec(30.0);
        AquaSolutionT<double> s;
        const AquaStatus status = aquaUnnormalised<double>(acc, mag, s);
        if (status == AquaStatus::AccelerometerInvalid) continue;
        CHECK(s.accelerometerNorm == doctest::Approx(acc.norm()).epsilon(1e-15));
        CHECK(s.squaredNorm == doctest::Approx(s.q.squaredNorm()).epsilon(1e-13));
        if (status != AquaStatus::Ok) continue;
        ++branches[acc(2) >= 0];
        // float: the same to float rounding.
        AquaSolutionT<float> f;
        REQUIRE(aquaUnnormalised<float>(acc.cast<float>(), mag.cast<float>(), f) == AquaStatus::Ok);
        CHECK(double(f.squaredNorm) == doctest::Approx(f.q.cast<double>().squaredNorm()).epsilon(1e-6));
        CHECK(double(f.accelerometerNorm) == doctest::Approx(acc.norm()).epsilon(1e-6));
    }
    CHECK(branches[0] > 1000);
    CHECK(branches[1] > 1000);
    // The field at an angle t from the accelerometer's axis, sin t = r (1 ± 1e-4), the heading both
    // ways and the accelerometer on both branches: accepted just outside the cone, refused inside.
    const double r = aquaMinimumHorizontalFieldRatio<double>();
    for (int i = 0; i < 400; ++i) {
        const Vec3 acc = noise.vec(5.0), side = noise.vec(1.0);
        const Vec3 axis = acc.normalized(), perpendicular = (side - side.dot(axis) * axis).normalized();
        for (double factor : {1.0 + 1e-4, 1.0 - 1e-4}) {
            const double sine = r * factor, cosine = std::sqrt(1 - sine * sine);
            const Vec3 mag = 40.0 * (cosine * (i % 2 ? 1.0 : -1.0) * axis + sine * perpendicular);
            AquaSolutionT<double> s;
            const AquaStatus status = aquaUnnormalised<double>(acc, mag, s);
            CHECK((status == AquaStatus::Ok) == (factor > 1));
        }
    }
}

// The measurement covariance the AQUA Kalman filter takes its correction with (its header comment):
// instead of R = σ_a² J_a J_aᵀ + σ_f² J_f J_fᵀ from AQUA's Jacobians (Valenti et al. 2016, IV-B),
// the same R from what AQUA's two vectors fix: z = exp(E/2) ⊗ z_true with earth-frame errors
// E_east, E_north (tilt) of variance σ_a²/|a|² each, and E_up = γ E_north + η (heading, the levelled
// field's slope γ = l_z/l_h couples the tilt into it) with var η = σ_f²/l_h²; δz = ½ E ⊗ z. They are
// one matrix, to first order, on any attitude and any pair of samples: this is what lets the
// filter take its correction as three scalar updates without a Jacobian.
TEST_CASE("AQUA's noise covariance from its Jacobians equals the earth-frame tilt/heading model") {
    Noise noise(11);
    double worst = 0;
    int cases = 0;
    for (int i = 0; i < 3000; ++i) {
        const Vec3 acc = noise.vec(5.0), mag = noise.vec(30.0);
        const double sa2 = std::exp(noise.n(noise.rng)), sf2 = std::exp(noise.n(noise.rng));
        Vec4 z;
        Matrix43T<double> ja, jf;
        if (aqua9D<double>(acc, mag, z, &ja, &jf) != AquaStatus::Ok) continue;
        AquaSolutionT<double> s;
        REQUIRE(aquaUnnormalised<double>(acc, mag, s) == AquaStatus::Ok);
        // Far from the heading's singularity only (field within 10° of the accelerometer's axis):
        // the first-order model and the Jacobians both hold there, but the check is relative.
        if (s.levelledFieldHorizontal < 0.17 * mag.norm() * s.accelerometerScale) continue;
        const Eigen::Matrix4d jacobianR = sa2 * ja * ja.transpose() + sf2 * jf * jf.transpose();
        const double tilt = sa2 / acc.squaredNorm();
        const double slope = s.levelledFieldVertical / s.levelledFieldHorizontal;
        const double horizontal = s.levelledFieldHorizontal / s.accelerometerScale;  // l_h in m's units
        const double heading = sf2 / (horizontal * horizontal);
        const Vec4 east = earthTangent(0, z), north = earthTangent(1, z), up = earthTangent(2, z);
        const Eigen::Matrix4d modelR =
            0.25 * (tilt * (east * east.transpose() + north * north.transpose()) +
                    tilt * slope * (north * up.transpose() + up * north.transpose()) +
                    (slope * slope * tilt + heading) * up * up.transpose());
        worst = std::max(worst, (modelR - jacobianR).norm() / jacobianR.norm());
        // z's own direction carries nothing in either (the filter's z zᵀ term stands for that).
        CHECK((jacobianR * z).norm() < 1e-12 * jacobianR.norm());
        ++cases;
    }
    CHECK(cases > 2000);
    CHECK(worst < 1e-10);
}

namespace {

// The paper's unit forms, written out as the textbook gives them (and as aqua.cpp had them before
// the attitude-only path): eq. 25 from â, eq. 26 R(q_acc) m, eq. 35 from the unit levelled field
// (ENU: onto +y), eq. 36 q = q_mag ⊗ q_acc. The reference the scaled, shared implementation must equal.
Vec4 paperAccelerometerQuaternion(const Vec3& a) {
    if (a(2) >= 0) {
        const double s = std::sqrt(2 * (1 + a(2)));
        return Vec4(s / 2, a(1) / s, -a(0) / s, 0);
    }
    const double t = std::sqrt(2 * (1 - a(2)));
    return Vec4(a(1) / t, t / 2, 0, a(0) / t);
}

Vec4 paperHeadingQuaternion(double lx, double ly) {
    const double g = std::sqrt(lx * lx + ly * ly), ux = lx / g, uy = ly / g;
    if (uy >= 0) {
        const double s = std::sqrt(2 * (1 + uy));
        return Vec4(s / 2, 0, 0, ux / s);
    }
    const double t = std::sqrt(2 * (1 - uy));
    return Vec4(ux / t, 0, 0, t / 2);
}

Vec4 paperAqua(const Vec3& acc, const Vec3& mag) {
    const Vec4 qAcc = paperAccelerometerQuaternion(acc.normalized());
    const Vec3 l = quat::toRotationMatrix<double>(qAcc) * mag;
    return quat::multiply<double>(paperHeadingQuaternion(l(0), l(1)), qAcc);
}

}  // namespace

TEST_CASE("the attitude-only AQUA is the attitude of the Jacobian path, bit for bit, on both branches of both factors") {
    Noise noise(2015);
    int branches[2][2] = {{0, 0}, {0, 0}};
    for (int i = 0; i < 20000; ++i) {
        const Vec3 acc = noise.vec(5.0), mag = noise.vec(30.0);
        Vec4 q, full;
        Matrix43T<double> dqda, dqdm;
        const AquaStatus status = aqua9D<double>(acc, mag, q);
        REQUIRE(aqua9D<double>(acc, mag, full, &dqda, &dqdm) == status);
        CHECK(q == full);
        Vec4 q6, full6;
        REQUIRE(aqua6D<double>(acc, q6) == AquaStatus::Ok);
        REQUIRE(aqua6D<double>(acc, full6, &dqda) == AquaStatus::Ok);
        CHECK(q6 == full6);
        AquaSolutionT<double> s, given;
        REQUIRE(aquaUnnormalised<double>(acc, mag, s) == status);
        REQUIRE(aquaUnnormalised<double>(acc, squaredNorm3(acc), mag, given) == status);  // the |a|² the core forms
        CHECK(s.q == given.q);
        CHECK(s.accelerometerScale == given.accelerometerScale);
        CHECK(s.levelledFieldVertical == given.levelledFieldVertical);
        CHECK(s.levelledFieldHorizontal == given.levelledFieldHorizontal);
        Vec4 attitude;
        REQUIRE(aquaAttitude<double>(acc, &mag, attitude));
        CHECK(attitude == q);
        REQUIRE(aquaAttitude<double>(acc, nullptr, attitude));
        CHECK(attitude == q6);
        if (status == AquaStatus::Ok) {
            const Vec3 l = quat::toRotationMatrix<double>(paperAccelerometerQuaternion(acc.normalized())) * mag;
            ++branches[acc(2) >= 0][l(1) >= 0];
        }
        // The same in float (the firmware's precision).
        Vector4T<float> qf, fullf;
        Matrix43T<float> ja, jm;
        const AquaStatus statusf = aqua9D<float>(acc.cast<float>(), mag.cast<float>(), qf);
        REQUIRE(aqua9D<float>(acc.cast<float>(), mag.cast<float>(), fullf, &ja, &jm) == statusf);
        CHECK(qf == fullf);
    }
    for (auto& accBranch : branches)
        for (int count : accBranch) CHECK(count > 3000);
}

TEST_CASE("AQUA's shared scaled implementation equals the paper's unit forms (eq. 25, 26, 35, 36) on random samples") {
    Noise noise(1930);
    double worst9D = 0, worst6D = 0, worstFloat = 0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3 acc = noise.vec(5.0), mag = noise.vec(30.0);
        Vec4 q;
        const AquaStatus status = aqua9D<double>(acc, mag, q);
        REQUIRE(status != AquaStatus::AccelerometerInvalid);
        Vec4 q6;
        REQUIRE(aqua6D<double>(acc, q6) == AquaStatus::Ok);
        const Vec4 paper6D = paperAccelerometerQuaternion(acc.normalized());
        worst6D = std::max(worst6D, (q6 - paper6D).norm());  // same branch, same sign: no ± to take
        CHECK((accelerometerQuaternion<double>(acc.normalized()) - paper6D).norm() < 1e-14);
        if (status != AquaStatus::Ok) {
            CHECK((q - paper6D).norm() < 1e-14);  // the accelerometer factor alone
            continue;
        }
        const Vec4 paper = paperAqua(acc, mag);
        worst9D = std::max(worst9D, (q - paper).norm());
        Vector4T<float> qf;
        REQUIRE(aqua9D<float>(acc.cast<float>(), mag.cast<float>(), qf) == AquaStatus::Ok);
        // Float against the double paper form: a few float roundings, the heading's amplified by
        // |m|/|m_h| (the field's conditioning, up to 1/aquaMinimumHorizontalFieldRatio); compared
        // as attitudes, since where the heading branch flips on rounding (l_y ≈ 0) q becomes −q.
        const Vec3 l = quat::toRotationMatrix<double>(paper) * mag;
        const double conditioning = mag.norm() / std::hypot(l(0), l(1));
        worstFloat = std::max(worstFloat, attitudeError(qf.cast<double>(), paper) / conditioning);
    }
    CHECK(worst6D < 1e-14);
    CHECK(worst9D < 1e-13);
    CHECK(worstFloat < 1e-6);
    MESSAGE("largest difference from the paper's forms: 6D " << worst6D << ", 9D " << worst9D << ", float "
            << worstFloat << " rad (per unit of |m|/|m_h|)");
}

TEST_CASE("the heading factor equals the paper's eq. 35 on both branches") {
    for (double angle = -3.14; angle < 3.14; angle += 0.01) {
        const double lx = 17.0 * std::sin(angle), ly = 17.0 * std::cos(angle);
        CHECK((headingQuaternion<double>(lx, ly) - paperHeadingQuaternion(lx, ly)).norm() < 1e-14);
    }
}
