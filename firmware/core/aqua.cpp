#include "core/aqua.hpp"

#include "core/sample_checks.hpp"

#include <Eigen/Geometry>  // cross product
#include <cmath>
#include <limits>

namespace strapdown {
namespace {

// Eq. 35 times its denominator, from the levelled field (l_x, l_y) and G = √(l_x² + l_y²):
// q_mag' = (G + l_y, 0, 0, l_x) for l_y ≥ 0, (l_x, 0, 0, G − l_y) otherwise (the branch whose
// first or last component stays away from zero), returned as its two non-zero components.
template <typename S> inline void headingFactor(S lx, S ly, S horizontal, S& h0, S& h3) {
    if (notNegativeValue(ly)) {  // l_y ≥ 0 (l_y is not NaN: G would be, and the field refused)
        h0 = horizontal + ly, h3 = lx;
    } else {
        h0 = lx, h3 = horizontal - ly;
    }
}

// The scaled factors AQUA's attitude is made of, for the Jacobians (aquaJacobians) to start from
// the very values the attitude was composed of.
template <typename S> struct AquaFactorsT {
    Vector4T<S> accelerometer;  // q_acc' = |a| s q_acc (eq. 25)
    Vector3T<S> levelledField;  // l' = |q_acc'|² R(q_acc) m (eq. 26)
    S h0, h3;                   // q_mag' = (h0, 0, 0, h3) (eq. 35)
};

// AQUA itself, once, for every entry point (the attitude-only ones, the Kalman filter's scaled one
// and the one with Jacobians): eq. 25, 26, 35 and 36 in their scaled forms (aqua.hpp,
// aquaUnnormalised). `mag` null: the accelerometer factor alone (returned as MagnetometerInvalid).
// `accNorm2` is |a|² (the caller's, when it has it). `factors`, when non-null, receives the
// factors q is composed of.
template <typename S>
AquaStatus aquaSolve(const Vector3T<S>& acc, S accNorm2, const Vector3T<S>* mag, AquaSolutionT<S>& out,
                     AquaFactorsT<S>* factors) {
    if (!allFinite3(acc)) return AquaStatus::AccelerometerInvalid;
    const S accNorm = std::sqrt(accNorm2);
    // |a| > 0 by its bits: a NaN (from a caller's |a|² < 0) fails the finite test as well.
    if (!positiveValue(accNorm) || !isFiniteValue(accNorm)) return AquaStatus::AccelerometerInvalid;
    // Eq. 25 times |a| s (s = √(2(1 ± â_z)) its denominator), so neither a nor q_acc is normalised;
    // then eq. 26, l' = (w² − rᵀr) m + 2 (rᵀm) r + 2 w (r × m) for q_acc' = (w, r). One branch
    // is written out: for a_z < 0, eq. 25's other branch (a_y, |a| − a_z, 0, a_x) is the first one
    // of the sample turned by 180° about x, a' = (a_x, −a_y, −a_z), times e_x = (0, 1, 0, 0):
    // q_acc'(a) = q_acc'(a') ⊗ e_x, and then l' = R(q_acc'(a')) m' with m' = (m_x, −m_y, −m_z)
    // (e_x ⊗ m ⊗ e_x* turns m alike), q' = q_mag' ⊗ q_acc'(a') ⊗ e_x. The sign flips are exact;
    // the branch taken as before (a' has a'_z > 0, its first branch far from its singularity), so
    // the same attitude to rounding with less code (tests/core/test_aqua.cpp: against the paper's
    // unit forms on both branches). Of the first branch's scalars, by identities
    // (|a|² = a_x² + a_y² + a_z²): |q_acc'|² = 2 |a| (|a| + a_z) = |a| · 2w and
    // w² − rᵀr = 2 a_z (|a| + a_z) = a_z · 2w, two multiplications and three additions fewer.
    // The field read only when it is finite (it is used then only); zero otherwise.
    const bool upperBranch = notNegativeValue(acc(2));  // a_z ≥ 0 (a_z is finite here)
    const S ax = acc(0), ay = upperBranch ? acc(1) : -acc(1), az = upperBranch ? acc(2) : -acc(2);
    const bool magFinite = mag != nullptr && allFinite3(*mag);
    S m0 = S(0), m1 = S(0), m2 = S(0);
    if (magFinite) {
        m0 = (*mag)(0);
        m1 = upperBranch ? (*mag)(1) : -(*mag)(1);
        m2 = upperBranch ? (*mag)(2) : -(*mag)(2);
    }
    const S w = accNorm + az, x = ay, y = -ax;  // q_acc'(a') = (w, x, y, 0)
    const S w2 = twice(w);  // the doublings exact: on the bits, not by a float operation (quaternion.hpp)
    const S accScale = accNorm * w2;
    const S k = az * w2, d2 = twice(x * m0 + y * m1), wm = w2 * m2;
    const S lx = k * m0 + d2 * x + wm * y;
    const S ly = k * m1 + d2 * y - wm * x;
    const S lz = k * m2 + w2 * (x * m1 - y * m0);
    // (w, x, y, 0) ⊗ e_x = (−x, w, 0, −y) for the other branch: (a_y, |a| − a_z, 0, a_x).
    out.q = upperBranch ? Vector4T<S>(w, x, y, S(0)) : Vector4T<S>(-x, w, S(0), -y);
    out.accelerometerScale = accScale;
    out.levelledFieldVertical = S(0);
    out.levelledFieldHorizontal = S(0);
    out.accelerometerNorm = accNorm;
    out.squaredNorm = accScale;
    if (factors != nullptr) factors->accelerometer = out.q;
    if (!magFinite) return AquaStatus::MagnetometerInvalid;
    const S horizontal2 = lx * lx + ly * ly;
    // The ratio test of aquaMinimumHorizontalFieldRatio, r: |l'_h|² > r² |l'|², with |l'|² = |l'_h|² +
    // l'_z² the same as |l'_h|² > r²/(1 − r²) l'_z² (two multiplications, without |m|²: five fewer).
    // A zero field fails it (0 > 0), and one whose squares overflow is refused by the finite test.
    constexpr S ratio2 = aquaMinimumHorizontalFieldRatio<S>() * aquaMinimumHorizontalFieldRatio<S>();
    constexpr S verticalWeight = ratio2 / (S(1) - ratio2);
    // Both sides ≥ +0 and not NaN: compared on the bits (sample_checks.hpp).
    if (!isFiniteValue(horizontal2) || !exceedsNonNegative(horizontal2, verticalWeight * (lz * lz)))
        return AquaStatus::MagnetometerInvalid;
    const S horizontal = std::sqrt(horizontal2);
    S h0, h3;  // q_mag' = (h0, 0, 0, h3), eq. 35 times its denominator
    headingFactor<S>(lx, ly, horizontal, h0, h3);
    // Eq. 36, q' = q_mag' ⊗ q_acc'(a') (⊗ e_x), written out without the zero components.
    const S u0 = h0 * w, u1 = h0 * x - h3 * y, u2 = h0 * y + h3 * x, u3 = h3 * w;
    out.q = upperBranch ? Vector4T<S>(u0, u1, u2, u3) : Vector4T<S>(-u1, u0, u3, -u2);
    out.levelledFieldVertical = lz;
    out.levelledFieldHorizontal = horizontal;
    // |q'|² = |q_mag'|² |q_acc'|², |q_mag'|² = 2 G h with h = G + |l'_y| the branch's larger component (aqua.hpp).
    out.squaredNorm = twice(horizontal * (notNegativeValue(ly) ? h0 : h3)) * accScale;
    if (factors != nullptr) {
        factors->levelledField = Vector3T<S>(lx, ly, lz);
        factors->h0 = h0;
        factors->h3 = h3;
    }
    return AquaStatus::Ok;
}

// The Jacobians, apart from the attitude: only aqua9D's and aqua6D's Jacobian overloads (the
// tests, the host) call them, so a build that only takes attitudes (the MEKF's initialisation)
// links none of this.

template <typename S> Matrix3T<S> skew(const Vector3T<S>& v) {
    Matrix3T<S> m;
    m << S(0), -v(2), v(1),
         v(2), S(0), -v(0),
         -v(1), v(0), S(0);
    return m;
}

// ∂(R(q) v)/∂q (3×4) for the quadratic form R(q) v = (w² − rᵀr) v + 2 (rᵀv) r + 2 w (r × v).
template <typename S> Eigen::Matrix<S, 3, 4> rotatedVectorJacobian(const Vector4T<S>& q, const Vector3T<S>& v) {
    const S w = q(0);
    const Vector3T<S> r = q.template tail<3>();
    Eigen::Matrix<S, 3, 4> j;
    j.col(0) = S(2) * (w * v + r.cross(v));
    j.template rightCols<3>() =
        S(2) * (r.dot(v) * Matrix3T<S>::Identity() + r * v.transpose() - v * r.transpose() - w * skew(v));
    return j;
}

// ∂(v/|v|)/∂v.
template <typename S> Matrix3T<S> normalisationJacobian(const Vector3T<S>& v, S norm) {
    const Vector3T<S> u = v / norm;
    return (Matrix3T<S>::Identity() - u * u.transpose()) / norm;
}

// ∂q/∂a for the raw a, and ∂q/∂m when the field gave a heading, by the chain rule through the unit
// factors q = q_mag(l(q_acc(â(a)), m)) ⊗ q_acc(â(a)) (Valenti et al. 2016, section IV-B), at the
// factors aquaSolve composed q of.
template <typename S>
void aquaJacobians(const Vector3T<S>& acc, const Vector3T<S>* mag, const AquaFactorsT<S>& f, Matrix43T<S>* dqdAcc,
                   Matrix43T<S>* dqdMag) {
    const S accNorm = std::sqrt(acc.squaredNorm());
    const Matrix43T<S> dqAccda = accelerometerQuaternionJacobian<S>(acc / accNorm) * normalisationJacobian<S>(acc, accNorm);
    if (mag == nullptr) {
        if (dqdAcc) *dqdAcc = dqAccda;
        return;
    }
    const S accScale = f.accelerometer.squaredNorm();
    const Vector4T<S> qAcc = f.accelerometer / std::sqrt(accScale);
    const Vector4T<S> qMag = quat::normalised<S>(Vector4T<S>(f.h0, S(0), S(0), f.h3));
    const Matrix3T<S> rAcc = quat::toRotationMatrix<S>(qAcc);
    const Vector3T<S> l = f.levelledField / accScale;  // R(q_acc) m (eq. 26)
    const Matrix42T<S> dqMagdl = headingQuaternionJacobian<S>(l(0), l(1));
    const Eigen::Matrix<S, 4, 4> dqdqMag = quat::rightMatrix<S>(qAcc);
    const Eigen::Matrix<S, 4, 4> dqdqAcc = quat::leftMatrix<S>(qMag);
    const Eigen::Matrix<S, 4, 2> dqdl = dqdqMag * dqMagdl;
    if (dqdAcc) {
        const Eigen::Matrix<S, 2, 4> dldqAcc = rotatedVectorJacobian<S>(qAcc, *mag).template topRows<2>();
        *dqdAcc = (dqdqAcc + dqdl * dldqAcc) * dqAccda;
    }
    if (dqdMag) *dqdMag = dqdl * rAcc.template topRows<2>();
}

}  // namespace

template <typename S> Vector4T<S> accelerometerQuaternion(const Vector3T<S>& a) {
    AquaSolutionT<S> solution;
    // A direction that is not one (zero or not finite) has no attitude: NaN, as the unit formula gives.
    if (aquaSolve<S>(a, squaredNorm3(a), nullptr, solution, nullptr) == AquaStatus::AccelerometerInvalid) {
        return Vector4T<S>::Constant(std::numeric_limits<S>::quiet_NaN());
    }
    return quat::normalised<S>(solution.q);
}

template <typename S> Matrix43T<S> accelerometerQuaternionJacobian(const Vector3T<S>& a) {
    // Of the unit forms q = (s/2, a_y/s, −a_x/s, 0), s = √(2(1+a_z)), and q = (a_y/t, t/2, 0, a_x/t),
    // t = √(2(1−a_z)): eq. 25's quaternion over its own norm.
    const S ax = a(0), ay = a(1), az = a(2);
    Matrix43T<S> j;
    if (az >= S(0)) {
        const S s = std::sqrt(S(2) * (S(1) + az));
        const S s3 = s * s * s;
        j << S(0), S(0), S(1) / (S(2) * s),
             S(0), S(1) / s, -ay / s3,
             S(-1) / s, S(0), ax / s3,
             S(0), S(0), S(0);
    } else {
        const S t = std::sqrt(S(2) * (S(1) - az));
        const S t3 = t * t * t;
        j << S(0), S(1) / t, ay / t3,
             S(0), S(0), S(-1) / (S(2) * t),
             S(0), S(0), S(0),
             S(1) / t, S(0), ax / t3;
    }
    return j;
}

template <typename S> Vector4T<S> headingQuaternion(S lx, S ly) {
    S h0, h3;
    headingFactor<S>(lx, ly, std::sqrt(lx * lx + ly * ly), h0, h3);
    return quat::normalised<S>(Vector4T<S>(h0, S(0), S(0), h3));
}

template <typename S> Matrix42T<S> headingQuaternionJacobian(S lx, S ly) {
    // Of the rotation about the vertical by ψ, cos ψ = u_y, sin ψ = u_x, u = (l_x, l_y)/√Γ, in the
    // branch's unit form: (s/2, 0, 0, u_x/s), s = √(2(1+u_y)), or (u_x/t, 0, 0, t/2), t = √(2(1−u_y)).
    const S g = std::sqrt(lx * lx + ly * ly);
    const S ux = lx / g, uy = ly / g;
    Eigen::Matrix<S, 2, 2> dqdu;  // rows: q_w, q_z; columns: u_x, u_y
    if (uy >= S(0)) {
        const S s = std::sqrt(S(2) * (S(1) + uy));
        dqdu << S(0), S(1) / (S(2) * s),
                S(1) / s, -ux / (s * s * s);
    } else {
        const S t = std::sqrt(S(2) * (S(1) - uy));
        dqdu << S(1) / t, ux / (t * t * t),
                S(0), S(-1) / (S(2) * t);
    }
    Eigen::Matrix<S, 2, 2> dudl;
    dudl << S(1) - ux * ux, -ux * uy,
            -ux * uy, S(1) - uy * uy;
    dudl /= g;
    const Eigen::Matrix<S, 2, 2> d = dqdu * dudl;
    Matrix42T<S> j = Matrix42T<S>::Zero();
    j.row(0) = d.row(0);
    j.row(3) = d.row(1);
    return j;
}

template <typename S>
AquaStatus aquaUnnormalised(const Vector3T<S>& acc, const Vector3T<S>& mag, AquaSolutionT<S>& out) {
    return aquaSolve<S>(acc, squaredNorm3(acc), &mag, out, nullptr);
}

template <typename S>
AquaStatus aquaUnnormalised(const Vector3T<S>& acc, S accNorm2, const Vector3T<S>& mag, AquaSolutionT<S>& out) {
    return aquaSolve<S>(acc, accNorm2, &mag, out, nullptr);
}

template <typename S> AquaStatus aqua6D(const Vector3T<S>& acc, Vector4T<S>& q) {
    AquaSolutionT<S> solution;
    if (aquaSolve<S>(acc, squaredNorm3(acc), nullptr, solution, nullptr) == AquaStatus::AccelerometerInvalid)
        return AquaStatus::AccelerometerInvalid;
    q = quat::normalised<S>(solution.q);
    return AquaStatus::Ok;
}

template <typename S> AquaStatus aqua6D(const Vector3T<S>& acc, Vector4T<S>& q, Matrix43T<S>* dqdAcc) {
    AquaSolutionT<S> solution;
    AquaFactorsT<S> factors;
    if (aquaSolve<S>(acc, squaredNorm3(acc), nullptr, solution, &factors) == AquaStatus::AccelerometerInvalid)
        return AquaStatus::AccelerometerInvalid;
    q = quat::normalised<S>(solution.q);
    if (dqdAcc) aquaJacobians<S>(acc, nullptr, factors, dqdAcc, nullptr);
    return AquaStatus::Ok;
}

template <typename S> AquaStatus aqua9D(const Vector3T<S>& acc, const Vector3T<S>& mag, Vector4T<S>& q) {
    // The attitude is aquaUnnormalised's, normalised: one implementation of the algorithm.
    AquaSolutionT<S> solution;
    const AquaStatus status = aquaSolve<S>(acc, squaredNorm3(acc), &mag, solution, nullptr);
    if (status != AquaStatus::AccelerometerInvalid) q = quat::normalised<S>(solution.q);
    return status;
}

template <typename S>
AquaStatus aqua9D(const Vector3T<S>& acc, const Vector3T<S>& mag, Vector4T<S>& q, Matrix43T<S>* dqdAcc,
                  Matrix43T<S>* dqdMag) {
    AquaSolutionT<S> solution;
    AquaFactorsT<S> factors;
    const AquaStatus status = aquaSolve<S>(acc, squaredNorm3(acc), &mag, solution, &factors);
    if (status == AquaStatus::AccelerometerInvalid) return status;
    q = quat::normalised<S>(solution.q);
    if (dqdAcc != nullptr || dqdMag != nullptr)
        aquaJacobians<S>(acc, status == AquaStatus::Ok ? &mag : nullptr, factors, dqdAcc, dqdMag);
    return status;
}

template <typename S> bool aquaAttitude(const Vector3T<S>& acc, const Vector3T<S>* mag, Vector4T<S>& q) {
    // 9D when the field gives a heading, else the accelerometer factor alone (aquaSolve returns it).
    AquaSolutionT<S> solution;
    if (aquaSolve<S>(acc, squaredNorm3(acc), mag, solution, nullptr) == AquaStatus::AccelerometerInvalid) return false;
    q = quat::normalised<S>(solution.q);
    return true;
}

#define STRAPDOWN_AQUA_INSTANTIATE(S)                                                                              \
    template AquaStatus aquaUnnormalised<S>(const Vector3T<S>&, const Vector3T<S>&, AquaSolutionT<S>&);           \
    template AquaStatus aquaUnnormalised<S>(const Vector3T<S>&, S, const Vector3T<S>&, AquaSolutionT<S>&);        \
    template Vector4T<S> accelerometerQuaternion<S>(const Vector3T<S>&);                                         \
    template Matrix43T<S> accelerometerQuaternionJacobian<S>(const Vector3T<S>&);                                \
    template Vector4T<S> headingQuaternion<S>(S, S);                                                             \
    template Matrix42T<S> headingQuaternionJacobian<S>(S, S);                                                    \
    template AquaStatus aqua6D<S>(const Vector3T<S>&, Vector4T<S>&);                                             \
    template AquaStatus aqua6D<S>(const Vector3T<S>&, Vector4T<S>&, Matrix43T<S>*);                              \
    template AquaStatus aqua9D<S>(const Vector3T<S>&, const Vector3T<S>&, Vector4T<S>&);                         \
    template AquaStatus aqua9D<S>(const Vector3T<S>&, const Vector3T<S>&, Vector4T<S>&, Matrix43T<S>*, Matrix43T<S>*); \
    template bool aquaAttitude<S>(const Vector3T<S>&, const Vector3T<S>*, Vector4T<S>&);

STRAPDOWN_AQUA_INSTANTIATE(float)
STRAPDOWN_AQUA_INSTANTIATE(double)
#undef STRAPDOWN_AQUA_INSTANTIATE

}  // namespace strapdown
