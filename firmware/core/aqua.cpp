#include "core/aqua.hpp"

#include "core/sample_checks.hpp"

#include <Eigen/Geometry>  // cross product
#include <cmath>

namespace strapdown {
namespace {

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

}  // namespace

template <typename S>
Vector4T<S> accelerometerQuaternion(const Vector3T<S>& a, Matrix43T<S>* jacobian) {
    const S ax = a(0), ay = a(1), az = a(2);
    if (az >= S(0)) {
        // Rotation by acos(a_z) about â × e_z = (a_y, −a_x, 0):  q = (s/2, a_y/s, −a_x/s, 0), s = √(2(1+a_z)).
        const S s = std::sqrt(S(2) * (S(1) + az));
        if (jacobian) {
            const S s3 = s * s * s;
            *jacobian << S(0), S(0), S(1) / (S(2) * s),
                         S(0), S(1) / s, -ay / s3,
                         S(-1) / s, S(0), ax / s3,
                         S(0), S(0), S(0);
        }
        return Vector4T<S>(s / S(2), ay / s, -ax / s, S(0));
    }
    // a_z < 0: the rotation above composed with a half turn about the body x axis, which keeps the
    // denominator t = √(2(1−a_z)) away from zero:  q = (a_y/t, t/2, 0, a_x/t).
    const S t = std::sqrt(S(2) * (S(1) - az));
    if (jacobian) {
        const S t3 = t * t * t;
        *jacobian << S(0), S(1) / t, ay / t3,
                     S(0), S(0), S(-1) / (S(2) * t),
                     S(0), S(0), S(0),
                     S(1) / t, S(0), ax / t3;
    }
    return Vector4T<S>(ay / t, t / S(2), S(0), ax / t);
}

template <typename S>
Vector4T<S> headingQuaternion(S lx, S ly, Matrix42T<S>* jacobian) {
    // Rotation about the vertical by ψ with cos ψ = u_y, sin ψ = u_x, u = (l_x, l_y)/√Γ: it turns
    // the levelled field onto north (+y in ENU).
    const S g = std::sqrt(lx * lx + ly * ly);
    const S ux = lx / g, uy = ly / g;
    Vector4T<S> q;
    Eigen::Matrix<S, 2, 2> dqdu;  // rows: q_w, q_z; columns: u_x, u_y
    if (uy >= S(0)) {
        const S s = std::sqrt(S(2) * (S(1) + uy));
        q << s / S(2), S(0), S(0), ux / s;
        dqdu << S(0), S(1) / (S(2) * s),
                S(1) / s, -ux / (s * s * s);
    } else {
        const S t = std::sqrt(S(2) * (S(1) - uy));
        q << ux / t, S(0), S(0), t / S(2);
        dqdu << S(1) / t, ux / (t * t * t),
                S(0), S(-1) / (S(2) * t);
    }
    if (jacobian) {
        Eigen::Matrix<S, 2, 2> dudl;
        dudl << S(1) - ux * ux, -ux * uy,
                -ux * uy, S(1) - uy * uy;
        dudl /= g;
        const Eigen::Matrix<S, 2, 2> d = dqdu * dudl;
        jacobian->setZero();
        jacobian->row(0) = d.row(0);
        jacobian->row(3) = d.row(1);
    }
    return q;
}

template <typename S>
AquaStatus aqua6D(const Vector3T<S>& acc, Vector4T<S>& q, Matrix43T<S>* dqdAcc) {
    if (!allFinite3(acc)) return AquaStatus::AccelerometerInvalid;
    const S norm = acc.norm();
    if (!(norm > S(0)) || !std::isfinite(norm)) return AquaStatus::AccelerometerInvalid;
    const Vector3T<S> unit = acc / norm;
    if (dqdAcc) {
        Matrix43T<S> dqda;
        q = accelerometerQuaternion<S>(unit, &dqda);
        *dqdAcc = dqda * normalisationJacobian<S>(acc, norm);
    } else {
        q = accelerometerQuaternion<S>(unit);
    }
    return AquaStatus::Ok;
}

template <typename S>
AquaStatus aquaUnnormalised(const Vector3T<S>& acc, const Vector3T<S>& mag, AquaSolutionT<S>& out) {
    if (!allFinite3(acc)) return AquaStatus::AccelerometerInvalid;
    const S accNorm = std::sqrt(acc.squaredNorm());
    if (!(accNorm > S(0)) || !std::isfinite(accNorm)) return AquaStatus::AccelerometerInvalid;
    // Eq. 25 times |a| s (s = √(2(1 ± â_z)) its denominator), so neither a nor q_acc is normalised;
    // then eq. 26, l' = (w² − rᵀr) m + 2 (rᵀm) r + 2 w (r × m) for q_acc' = (w, r), each branch
    // written out without its zero component of r.
    const S ax = acc(0), ay = acc(1), az = acc(2);
    const S magNorm2 = allFinite3(mag) ? mag.squaredNorm() : S(0);
    const bool magOk = magNorm2 > S(0) && std::isfinite(magNorm2);
    const S m0 = mag(0), m1 = mag(1), m2 = mag(2);
    S w, x, y, z, lx, ly, lz, accScale;
    if (az >= S(0)) {
        w = accNorm + az, x = ay, y = -ax, z = S(0);  // r = (x, y, 0)
        const S ww = w * w, rr = x * x + y * y;
        accScale = ww + rr;
        const S k = ww - rr, d2 = S(2) * (x * m0 + y * m1), w2 = S(2) * w;
        lx = k * m0 + d2 * x + w2 * (y * m2);
        ly = k * m1 + d2 * y - w2 * (x * m2);
        lz = k * m2 + w2 * (x * m1 - y * m0);
    } else {
        w = ay, x = accNorm - az, y = S(0), z = ax;  // r = (x, 0, z)
        const S ww = w * w, rr = x * x + z * z;
        accScale = ww + rr;
        const S k = ww - rr, d2 = S(2) * (x * m0 + z * m2), w2 = S(2) * w;
        lx = k * m0 + d2 * x - w2 * (z * m1);
        ly = k * m1 + w2 * (z * m0 - x * m2);
        lz = k * m2 + d2 * z + w2 * (x * m1);
    }
    out.q = Vector4T<S>(w, x, y, z);
    out.accelerometerScale = accScale;
    out.levelledFieldVertical = S(0);
    out.levelledFieldHorizontal = S(0);
    if (!magOk) return AquaStatus::MagnetometerInvalid;
    const S horizontal2 = lx * lx + ly * ly;
    // |l'| = |q_acc'|² |m|: the ratio test of aquaMinimumHorizontalFieldRatio, squared.
    const S ratio2 = aquaMinimumHorizontalFieldRatio<S>() * aquaMinimumHorizontalFieldRatio<S>();
    if (!(horizontal2 > ratio2 * magNorm2 * accScale * accScale)) return AquaStatus::MagnetometerInvalid;
    const S horizontal = std::sqrt(horizontal2);
    // Eq. 35 times its denominator: q_mag' = (G + l'_y, 0, 0, l'_x) or (l'_x, 0, 0, G − l'_y); then
    // eq. 36, q' = q_mag' ⊗ q_acc', written out without the zero components.
    S h0, h3;  // q_mag' = (h0, 0, 0, h3)
    if (ly >= S(0)) {
        h0 = horizontal + ly, h3 = lx;
    } else {
        h0 = lx, h3 = horizontal - ly;
    }
    if (az >= S(0)) {  // z = 0
        out.q = Vector4T<S>(h0 * w, h0 * x - h3 * y, h0 * y + h3 * x, h3 * w);
    } else {           // y = 0
        out.q = Vector4T<S>(h0 * w - h3 * z, h0 * x, h3 * x, h0 * z + h3 * w);
    }
    out.levelledFieldVertical = lz;
    out.levelledFieldHorizontal = horizontal;
    return AquaStatus::Ok;
}

template <typename S>
AquaStatus aqua9D(const Vector3T<S>& acc, const Vector3T<S>& mag, Vector4T<S>& q, Matrix43T<S>* dqdAcc,
                  Matrix43T<S>* dqdMag) {
    // The attitude is aquaUnnormalised's, normalised: one implementation of the algorithm.
    AquaSolutionT<S> solution;
    const AquaStatus status = aquaUnnormalised<S>(acc, mag, solution);
    if (status == AquaStatus::AccelerometerInvalid) return status;
    q = solution.q / std::sqrt(solution.q.squaredNorm());
    const bool wantJacobians = dqdAcc != nullptr || dqdMag != nullptr;
    if (!wantJacobians) return status;

    // The Jacobians (Valenti et al. 2016, section IV-B) by the chain rule through the unit factors.
    Vector4T<S> qAcc;
    Matrix43T<S> dqAccda;
    aqua6D<S>(acc, qAcc, &dqAccda);
    if (status != AquaStatus::Ok) {
        if (dqdAcc) *dqdAcc = dqAccda;
        return status;
    }
    const Matrix3T<S> rAcc = quat::toRotationMatrix<S>(qAcc);
    const Vector3T<S> l = rAcc * mag;  // field in the levelled frame (eq. 26)
    Matrix42T<S> dqMagdl;
    const Vector4T<S> qMag = headingQuaternion<S>(l(0), l(1), &dqMagdl);
    {
        // q = q_mag(l(q_acc(a), m)) ⊗ q_acc(a): chain rule through both factors.
        const Eigen::Matrix<S, 4, 4> dqdqMag = quat::rightMatrix<S>(qAcc);
        const Eigen::Matrix<S, 4, 4> dqdqAcc = quat::leftMatrix<S>(qMag);
        const Eigen::Matrix<S, 4, 2> dqdl = dqdqMag * dqMagdl;
        if (dqdAcc) {
            const Eigen::Matrix<S, 2, 4> dldqAcc = rotatedVectorJacobian<S>(qAcc, mag).template topRows<2>();
            *dqdAcc = (dqdqAcc + dqdl * dldqAcc) * dqAccda;
        }
        if (dqdMag) *dqdMag = dqdl * rAcc.template topRows<2>();
    }
    return AquaStatus::Ok;
}

template <typename S> bool aquaAttitude(const Vector3T<S>& acc, const Vector3T<S>* mag, Vector4T<S>& q) {
    // aqua9D falls back to the accelerometer-only quaternion itself when the field gives no heading.
    const AquaStatus status = mag != nullptr ? aqua9D<S>(acc, *mag, q) : aqua6D<S>(acc, q);
    return status != AquaStatus::AccelerometerInvalid;
}

template AquaStatus aquaUnnormalised<float>(const Vector3T<float>&, const Vector3T<float>&, AquaSolutionT<float>&);
template AquaStatus aquaUnnormalised<double>(const Vector3T<double>&, const Vector3T<double>&, AquaSolutionT<double>&);
template Vector4T<float> accelerometerQuaternion<float>(const Vector3T<float>&, Matrix43T<float>*);
template Vector4T<double> accelerometerQuaternion<double>(const Vector3T<double>&, Matrix43T<double>*);
template Vector4T<float> headingQuaternion<float>(float, float, Matrix42T<float>*);
template Vector4T<double> headingQuaternion<double>(double, double, Matrix42T<double>*);
template AquaStatus aqua6D<float>(const Vector3T<float>&, Vector4T<float>&, Matrix43T<float>*);
template AquaStatus aqua6D<double>(const Vector3T<double>&, Vector4T<double>&, Matrix43T<double>*);
template AquaStatus aqua9D<float>(const Vector3T<float>&, const Vector3T<float>&, Vector4T<float>&,
                                  Matrix43T<float>*, Matrix43T<float>*);
template bool aquaAttitude<float>(const Vector3T<float>&, const Vector3T<float>*, Vector4T<float>&);
template bool aquaAttitude<double>(const Vector3T<double>&, const Vector3T<double>*, Vector4T<double>&);
template AquaStatus aqua9D<double>(const Vector3T<double>&, const Vector3T<double>&, Vector4T<double>&,
                                   Matrix43T<double>*, Matrix43T<double>*);

}  // namespace strapdown
