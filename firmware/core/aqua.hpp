// AQUA, the algebraic quaternion algorithm: attitude from one accelerometer and one
// magnetometer sample, in closed form (Valenti, Dryanovski & Xiao, "Keeping a Good Attitude: A
// Quaternion-Based Orientation Filter for IMUs and MARGs", Sensors 15(8):19302-19330, 2015).
//
//   q = q_mag ⊗ q_acc
//
// q_acc is the smallest rotation that turns the measured specific force onto the earth's up axis
// (Valenti's eq. 25, with both branches a_z ≥ 0 and a_z < 0 so no attitude is singular); q_mag
// is a rotation about the earth's vertical axis that turns the horizontal part of the levelled
// magnetic field onto north (eq. 35, both branches). The magnetometer therefore acts on heading
// only: a disturbed field can never tilt the solution.
//
// Frames: Valenti writes the global-to-local quaternion; Strapdown's q_EB is its conjugate, and
// Strapdown's earth frame is ENU (north = +y) where Valenti's is x-north, so the heading branch
// here aligns the field with +y. With that, q_EB = conj(q_LG,Valenti) up to a 90° heading offset.
//
// The Jacobians ∂q/∂a and ∂q/∂m (with respect to the raw, unnormalised vectors) are how the
// AQUA Kalman filter's paper propagates sensor noise into its measurement covariance R_k (Valenti
// et al., IEEE TIM 65(2):467-481, 2016, section IV-B); the filter here uses the same R_k in closed
// form (aqua_kalman_filter.hpp), and the tests hold the two equal through these Jacobians.
#pragma once

#include "core/quaternion.hpp"

namespace strapdown {

template <typename Scalar> using Matrix43T = Eigen::Matrix<Scalar, 4, 3>;
template <typename Scalar> using Matrix42T = Eigen::Matrix<Scalar, 4, 2>;

enum class AquaStatus : unsigned char {
    Ok = 0,
    AccelerometerInvalid,  // not finite, or zero length: no attitude at all
    MagnetometerInvalid,   // not finite, zero length, or (nearly) parallel to gravity: no heading
};

// Quaternion of the accelerometer alone (6D AQUA, eq. 25) from a *unit* specific-force vector:
// eq. 25's scaled factor (aquaUnnormalised) over its norm. Heading is arbitrary (a different one on
// each branch). Its Jacobian ∂q_acc/∂â (4×3) is apart, so an attitude-only build links none of it.
template <typename Scalar> Vector4T<Scalar> accelerometerQuaternion(const Vector3T<Scalar>& aUnit);
template <typename Scalar> Matrix43T<Scalar> accelerometerQuaternionJacobian(const Vector3T<Scalar>& aUnit);

// Heading quaternion (eq. 35 in ENU) from the levelled field l = R(q_acc) m. Only the direction
// of (l_x, l_y) matters; it must not be zero. Its Jacobian ∂q_mag/∂(l_x, l_y) (4×2) is apart.
template <typename Scalar> Vector4T<Scalar> headingQuaternion(Scalar lx, Scalar ly);
template <typename Scalar> Matrix42T<Scalar> headingQuaternionJacobian(Scalar lx, Scalar ly);

// Smallest ratio |horizontal part of the levelled field| / |m| for which a heading is computed:
// below it (field within ~0.6° of vertical) the heading is ill-conditioned and refused.
template <typename Scalar> constexpr Scalar aquaMinimumHorizontalFieldRatio() { return Scalar(0.01); }

// AQUA before its last normalisation, with the levelled field: what the AQUA Kalman filter needs
// per step, without a division or a square root more than the algorithm's two (|a| and the
// horizontal field's length). Each factor is formed as a positive multiple of its unit form,
//   q_acc' = |a| s q_acc = (|a| + a_z, a_y, −a_x, 0) or (a_y, |a| − a_z, 0, a_x)   (eq. 25's branches)
//   l'     = q_acc' ⊗ m ⊗ q_acc'* = |q_acc'|² R(q_acc) m                            (eq. 26)
//   q_mag' = (G + l'_y, 0, 0, l'_x) or (l'_x, 0, 0, G − l'_y),  G = √(l'_x² + l'_y²)  (eq. 35's branches)
//   q'     = q_mag' ⊗ q_acc', a positive multiple of aqua9D's q (same branches, same sign).
template <typename Scalar> struct AquaSolutionT {
    Vector4T<Scalar> q;              // a positive multiple of AQUA's q_EB (q_acc' alone when the field is refused)
    Scalar accelerometerScale;       // |q_acc'|² = 2 |a| (|a| ± a_z)
    Scalar levelledFieldVertical;    // l'_z = |q_acc'|² (m · â)
    Scalar levelledFieldHorizontal;  // G = |q_acc'|² |m − (m · â) â|
    Scalar accelerometerNorm;        // |a|, the square root the solution takes (a caller that needs |a| spares its own)
    // |q|², from the factors (no sum of squares): |q_mag'|² = (G ± l'_y)² + l'_x² = 2 G (G ± l'_y), the
    // larger of q_mag''s two components times 2 G, so |q|² = 2 G h_max |q_acc'|²; |q_acc'|² alone
    // when the field is refused.
    Scalar squaredNorm;
};
template <typename Scalar>
AquaStatus aquaUnnormalised(const Vector3T<Scalar>& acc, const Vector3T<Scalar>& mag, AquaSolutionT<Scalar>& out);
// The same with |a|² = accNorm2 given (a filter that has it spares a squared norm; the same result).
template <typename Scalar>
AquaStatus aquaUnnormalised(const Vector3T<Scalar>& acc, Scalar accNorm2, const Vector3T<Scalar>& mag,
                            AquaSolutionT<Scalar>& out);

// Full AQUA: q_EB from raw accelerometer (any unit) and magnetometer (any unit) samples: the
// attitude alone (aquaUnnormalised's, normalised), or with ∂q/∂a and ∂q/∂m (4×3 each) for the raw
// vectors. Two overloads, not default arguments, so that a build taking attitudes only links no
// Jacobian code; both compose q from the same code. On MagnetometerInvalid `q` is still written
// with the accelerometer-only quaternion (and only ∂q/∂a).
template <typename Scalar>
AquaStatus aqua9D(const Vector3T<Scalar>& acc, const Vector3T<Scalar>& mag, Vector4T<Scalar>& q);
template <typename Scalar>
AquaStatus aqua9D(const Vector3T<Scalar>& acc, const Vector3T<Scalar>& mag, Vector4T<Scalar>& q,
                  Matrix43T<Scalar>* dqdAcc, Matrix43T<Scalar>* dqdMag);

// Accelerometer-only AQUA from a raw accelerometer sample; with ∂q/∂a (4×3) in the second form.
template <typename Scalar> AquaStatus aqua6D(const Vector3T<Scalar>& acc, Vector4T<Scalar>& q);
template <typename Scalar> AquaStatus aqua6D(const Vector3T<Scalar>& acc, Vector4T<Scalar>& q, Matrix43T<Scalar>* dqdAcc);

// The best attitude one sample gives: 9D when the field allows a heading, else 6D (heading from the
// branch). False only when the accelerometer is unusable. This is how the filters initialise.
template <typename Scalar>
bool aquaAttitude(const Vector3T<Scalar>& acc, const Vector3T<Scalar>* mag, Vector4T<Scalar>& q);

}  // namespace strapdown
