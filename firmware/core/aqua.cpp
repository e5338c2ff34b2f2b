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
AquaStatus aqua9D(const Vector3T<S>& acc, const Vector3T<S>& mag, Vector4T<S>& q, Matrix43T<S>* dqdAcc,
                  Matrix43T<S>* dqdMag) {
    Vector4T<S> qAcc;
    Matrix43T<S> dqAccda;
    const bool wantJacobians = dqdAcc != nullptr || dqdMag != nullptr;
    const AquaStatus accStatus = aqua6D<S>(acc, qAcc, wantJacobians ? &dqAccda : nullptr);
    if (accStatus != AquaStatus::Ok) return accStatus;

    const S magNorm = allFinite3(mag) ? mag.norm() : S(0);
    if (!(magNorm > S(0)) || !std::isfinite(magNorm)) {
        q = qAcc;
        if (dqdAcc) *dqdAcc = dqAccda;
        return AquaStatus::MagnetometerInvalid;
    }
    const Matrix3T<S> rAcc = quat::toRotationMatrix<S>(qAcc);
    const Vector3T<S> l = rAcc * mag;  // field in the levelled frame (eq. 26)
    const S horizontal = std::sqrt(l(0) * l(0) + l(1) * l(1));
    if (!(horizontal > aquaMinimumHorizontalFieldRatio<S>() * magNorm)) {
        q = qAcc;
        if (dqdAcc) *dqdAcc = dqAccda;
        return AquaStatus::MagnetometerInvalid;
    }
    Matrix42T<S> dqMagdl;
    const Vector4T<S> qMag = headingQuaternion<S>(l(0), l(1), wantJacobians ? &dqMagdl : nullptr);
    q = quat::multiply<S>(qMag, qAcc);  // eq. 36, in q_EB form

    if (wantJacobians) {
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
