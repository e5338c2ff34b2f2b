// Quaternion helpers on plain Eigen vectors.
//
// Convention, used everywhere in Strapdown (firmware, binding, host):
//   * Hamilton quaternions, scalar first: q = (w, x, y, z), stored as an Eigen 4-vector.
//   * An attitude quaternion q_EB rotates vectors from the body frame B (the IMU board's axes)
//     into the earth frame E:  v_E = q ⊗ (0, v_B) ⊗ q*,  i.e.  v_E = R(q) v_B.
//   * Earth frame E is East-North-Up (ENU), with "north" the horizontal magnetic north.
//     MAVLink's NED/FRD frames are converted at the protocol edge, never here.
//   * Units: rad, rad/s, m/s², µT, s.
//
// Eigen::Quaternion stores (x, y, z, w) and its coefficient order is a classic source of bugs, so
// the core uses Vector4 with an explicit (w, x, y, z) layout and these few free functions.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace strapdown {

template <typename Scalar> using Vector3T = Eigen::Matrix<Scalar, 3, 1>;
template <typename Scalar> using Vector4T = Eigen::Matrix<Scalar, 4, 1>;
template <typename Scalar> using Matrix3T = Eigen::Matrix<Scalar, 3, 3>;
template <typename Scalar> using Matrix4T = Eigen::Matrix<Scalar, 4, 4>;

// 2x and x/2, exact in binary floating point: for a float whose result is normal, a step of the
// exponent field instead of a software addition or multiplication (on the cores without an FPU,
// ~10 integer instructions instead of a ~65-instruction __addsf3 or ~105-instruction __mulsf3);
// zero, subnormals, infinities and NaN, and results that would leave the normal range, take the
// arithmetic. The same bits as x + x and x * 0.5 (tests/core/test_quaternion.cpp).
// By type, not template: avr-gcc's double is binary32 too, and double on the host has an FPU.
inline float twice(float x) {
    uint32_t bits;
    std::memcpy(&bits, &x, 4);
    const uint32_t exponent = bits & 0x7f800000ul;
    if (exponent == 0 || exponent >= 0x7f000000ul) return x + x;
    bits += 0x00800000ul;
    std::memcpy(&x, &bits, 4);
    return x;
}
inline float half(float x) {
    uint32_t bits;
    std::memcpy(&bits, &x, 4);
    const uint32_t exponent = bits & 0x7f800000ul;
    if (exponent <= 0x00800000ul || exponent == 0x7f800000ul) return x * 0.5f;
    bits -= 0x00800000ul;
    std::memcpy(&x, &bits, 4);
    return x;
}
// |x| < limit for a positive limit: for float an integer comparison of the bits without the sign
// (the order of non-negative floats is that of their bits; NaN compares above every limit).
inline bool magnitudeBelow(float x, float limit) {
    uint32_t bits, limitBits;
    std::memcpy(&bits, &x, 4);
    std::memcpy(&limitBits, &limit, 4);
    return (bits & 0x7fffffffu) < limitBits;
}
inline bool magnitudeBelow(double x, double limit) { return std::abs(x) < limit; }
// a == b for values neither NaN nor zero (where the bits and the comparison differ: NaN ≠ NaN,
// +0 = −0): an integer comparison instead of a soft-float one (__cmpsf2, ~60 AVR cycles).
inline bool sameBits(float a, float b) {
    uint32_t aBits, bBits;  // memcpy into integers rather than memcmp: avr-gcc calls memcmp
    std::memcpy(&aBits, &a, 4);
    std::memcpy(&bBits, &b, 4);
    return aBits == bBits;
}
inline bool sameBits(double a, double b) { return a == b; }
inline double twice(double x) { return x + x; }
inline double half(double x) { return x * 0.5; }

// |v|² of three values, summed left to right (as the MEKF's dot products): one fixed order on every
// build (Eigen's squaredNorm() sums in an order that depends on its vectorisation), without the
// out-of-line expression templates that come with Eigen's at -Os (AVR: ~450 bytes).
// a · b with a's elements `stride` apart (3: a row of a column-major 3×3 matrix), summed left to
// right; |v|² is v · v, the same products and sums: one copy of the code for both.
template <typename S> [[gnu::noinline]] S dot3(const S* a, const S* b, uint8_t stride = 1) {
    return a[0] * b[0] + a[stride] * b[1] + a[2 * stride] * b[2];
}
template <typename S> inline S squaredNorm3(const S* v) { return dot3(v, v); }
template <typename S> inline S squaredNorm3(const Vector3T<S>& v) { return squaredNorm3(v.data()); }

namespace quat {

template <typename S> inline Vector4T<S> identity() { return Vector4T<S>(S(1), S(0), S(0), S(0)); }

template <typename S> inline Vector4T<S> conjugate(const Vector4T<S>& q) {
    return Vector4T<S>(q(0), -q(1), -q(2), -q(3));
}

// Hamilton product p ⊗ q. Component i is the sum of the 16 products' four p_j q_(i xor j)
// (q's index in the term of p_j is i XOR j), with the signs of kHamiltonNegative, summed in the
// order j = 0…3 of the textbook form
//   (p0 q0 − p1 q1 − p2 q2 − p3 q3,  p0 q1 + p1 q0 + p2 q3 − p3 q2,
//    p0 q2 − p1 q3 + p2 q0 + p3 q1,  p0 q3 + p1 q2 − p2 q1 + p3 q0),
// so the same operations and the same bits (a − t is a + (−t) in IEEE 754), as one loop: on the
// cores without an FPU a float operation's call site is ~24 bytes, and the loop has 2 of them where
// the written-out form has 28 (AVR: 694 -> 252 bytes, ~250 cycles more a product). A scalar part of
// exactly 1 (the MEKF's first-order correction (1, δθ/2)) is not multiplied: 1 · x is x, the same
// bits as the product, four multiplications fewer (tests/core/test_quaternion.cpp).
constexpr uint16_t kHamiltonNegative = 0x428E;  // bit 4 i + j: the term p_j q_(i xor j) of component i is subtracted
template <typename S> inline Vector4T<S> multiply(const Vector4T<S>& p, const Vector4T<S>& q) {
    Vector4T<S> r;
    const bool unitScalar = sameBits(p(0), S(1));
    unsigned negative = kHamiltonNegative;  // shifted a term at a time: AVR shifts by a variable count in a loop
    for (uint8_t i = 0; i < 4; ++i) {
        S sum = unitScalar ? q(i) : p(0) * q(i);
        for (uint8_t j = 1; j < 4; ++j) {
            negative >>= 1;
            const S term = p(j) * q(i ^ j);
            sum += negative & 1u ? -term : term;
        }
        negative >>= 1;
        r(i) = sum;
    }
    return r;
}

// (1, v) ⊗ q: the Hamilton product with a quaternion whose scalar part is exactly 1 (multiply()
// then skips its four products by 1: the same bits).
template <typename S> inline Vector4T<S> multiplyUnitScalar(const Vector3T<S>& v, const Vector4T<S>& q) {
    return multiply<S>(Vector4T<S>(S(1), v(0), v(1), v(2)), q);
}

// [p]_L such that p ⊗ q = [p]_L q.
template <typename S> inline Matrix4T<S> leftMatrix(const Vector4T<S>& p) {
    Matrix4T<S> m;
    m << p(0), -p(1), -p(2), -p(3),
         p(1),  p(0), -p(3),  p(2),
         p(2),  p(3),  p(0), -p(1),
         p(3), -p(2),  p(1),  p(0);
    return m;
}

// [q]_R such that p ⊗ q = [q]_R p.
template <typename S> inline Matrix4T<S> rightMatrix(const Vector4T<S>& q) {
    Matrix4T<S> m;
    m << q(0), -q(1), -q(2), -q(3),
         q(1),  q(0),  q(3), -q(2),
         q(2), -q(3),  q(0),  q(1),
         q(3),  q(2), -q(1),  q(0);
    return m;
}

// R(q): the rotation matrix with v_E = R(q) v_B for a unit q = q_EB. Doubling is exact in binary
// floating point, so the doubled components taken first (t = 2x, …, by additions) give the same
// bits as the textbook 2 (x y − w z), … with 9 multiplications instead of 27. One loop over the
// cyclic (i, j, k): R_ii = 1 − (t_j v_j + t_k v_k), R_ij = t_i v_j − w t_k, R_ji = t_i v_j + w t_k
// (v = (x, y, z); t_i v_j = 2 v_i v_j exactly either way round), the same operations as the nine
// entries written out with a third of their call sites (tests/core/test_quaternion.cpp: the
// textbook form, bit for bit).
template <typename S> inline Matrix3T<S> toRotationMatrix(const Vector4T<S>& q) {
    const S w = q(0);
    S t[3], squares[3];
    for (uint8_t i = 0; i < 3; ++i) {
        t[i] = twice(q(1 + i));
        squares[i] = t[i] * q(1 + i);
    }
    Matrix3T<S> r;
    for (uint8_t i = 0; i < 3; ++i) {
        const uint8_t j = i == 2 ? 0 : i + 1, k = j == 2 ? 0 : j + 1;
        r(i, i) = S(1) - (squares[j] + squares[k]);
        const S product = t[i] * q(1 + j), turn = w * t[k];
        r(i, j) = product - turn;
        r(j, i) = product + turn;
    }
    return r;
}

// v_E = R(q) v_B.
template <typename S> inline Vector3T<S> rotate(const Vector4T<S>& q, const Vector3T<S>& v) {
    return toRotationMatrix(q) * v;
}

// Rotation by `angle` [rad] about the unit vector `axis`.
template <typename S> inline Vector4T<S> fromAxisAngle(const Vector3T<S>& axis, S angle) {
    const S h = angle / S(2);
    const S s = std::sin(h);
    return Vector4T<S>(std::cos(h), axis(0) * s, axis(1) * s, axis(2) * s);
}

// exp of the pure quaternion (0, θ/2): the rotation by the rotation vector θ [rad].
template <typename S> inline Vector4T<S> fromRotationVector(const Vector3T<S>& theta) {
    const S angle2 = squaredNorm3(theta);
    if (angle2 < S(1e-4)) {
        // |θ| < 0.01 rad (every estimator step): cos and sin(|θ|/2)/|θ| by their series, exact
        // to 1e-12, then normalised; no trigonometric call and no square root of a tiny number.
        const S c = S(1) - angle2 / S(8) + angle2 * angle2 / S(384);
        const S k = S(0.5) - angle2 / S(48);
        return Vector4T<S>(c, k * theta(0), k * theta(1), k * theta(2)).normalized();
    }
    const S angle = std::sqrt(angle2);
    return fromAxisAngle<S>(theta / angle, angle);
}

// fromRotationVector without its final normalisation, for a caller that normalises once per step
// (the MEKF): for |θ| < 0.01 rad the series is unit to 1e-12; up to 0.1 rad (a fast turn at a low
// rate: 5 rad/s at 50 Hz) two more terms of each series keep it unit to 1e-15 (the first terms
// left out: |θ|⁸/10321920 and |θ|⁸/185794560), without the sin, cos, square root and four
// divisions of the exact form, which a longer θ takes: the result is unit to rounding either way.
// `angle2` = |θ|², which the caller has already.
// The vector part in one loop for both forms, θ_i k (series) or (θ_i / |θ|) sin(|θ|/2) (exact, as
// fromAxisAngle(θ / |θ|, |θ|)): one call site of its product (and division) on a core without an
// FPU, the same operations. θ read through a pointer: the MEKF's δθ is the head of its error state.
template <typename S> inline Vector4T<S> fromRotationVectorUnnormalised(const S* theta, S angle2) {
    // angle2 ≥ 0 (or NaN): |angle2| < limit is angle2 < limit, a bit test rather than a soft-float comparison
    const bool series = magnitudeBelow(angle2, S(1e-2));
    Vector4T<S> q;
    S factor, angle = S(0);  // k, or sin(|θ|/2) with |θ| = angle
    if (series) {
        // Up to |θ|⁶ (|θ| ≥ 0.01 rad), or without the last term of cos and the last two of
        // sin(|θ|/2)/|θ|: one copy of the nested products with those coefficients zero, which is the
        // shorter form exactly (|θ|² × 0 = 0 and c − 0 = c), on the AVR one call site of each float
        // operation rather than two forms (~300 cycles more per step for the products by zero).
        const bool shorter = magnitudeBelow(angle2, S(1e-4));
        const S c6 = shorter ? S(0) : S(1) / S(46080), s4 = shorter ? S(0) : S(1) / S(3840),
                s6 = shorter ? S(0) : S(1) / S(645120);
        q(0) = S(1) - angle2 * (S(1) / S(8) - angle2 * (S(1) / S(384) - angle2 * c6));
        factor = S(0.5) - angle2 * (S(1) / S(48) - angle2 * (s4 - angle2 * s6));
    } else {
        angle = std::sqrt(angle2);
        const S halfAngle = angle / S(2);
        q(0) = std::cos(halfAngle);
        factor = std::sin(halfAngle);
    }
    for (uint8_t i = 0; i < 3; ++i) q(1 + i) = (series ? theta[i] : theta[i] / angle) * factor;
    return q;
}
template <typename S> inline Vector4T<S> fromRotationVectorUnnormalised(const Vector3T<S>& theta, S angle2) {
    return fromRotationVectorUnnormalised<S>(theta.data(), angle2);
}

// |q|², summed in the order q_0² + q_1² + q_2² + q_3²: a loop, one call site of each float
// operation on a core without an FPU (Eigen's squaredNorm() sums in an order of its own).
template <typename S> [[gnu::always_inline]] inline S squaredNorm4(const Vector4T<S>& q) {
    S norm2 = q(0) * q(0);
    for (uint8_t i = 1; i < 4; ++i) norm2 += q(i) * q(i);
    return norm2;
}

// q / |q|: √|q|², then q_i / |q|, element by element (Eigen's q.normalized() comes with
// out-of-line expression templates at -Os, AVR: ~250 bytes). The one exact normalisation of the
// core: AQUA's attitudes (aqua.cpp) and the MEKF's initial one.
template <typename S> inline Vector4T<S> normalised(const Vector4T<S>& q) {
    const S norm = std::sqrt(squaredNorm4(q));
    Vector4T<S> unit;
    for (uint8_t i = 0; i < 4; ++i) unit(i) = q(i) / norm;
    return unit;
}

// q / |q| for a q already unit to within 1e-5 (a product of unit quaternions, rounding), without a
// square root or a division: (1 + e)^(−1/2) = 1 − e/2 + 3e²/8 − …, |e| < 1e-5 leaves < 4e-16;
// anything farther from unit takes the square root.
// For |e| < 256 ε the 3e²/8 term is below 1/100 ulp of 1 (float: |e| < 3e-5; a product of unit
// quaternions is off by a few ε): the factor is 1 − e/2, and when that rounds to 1, q is kept.
// `n2` = |q|², for a caller that has it (it tested it); the one-argument form sums it.
template <typename S> inline Vector4T<S> normalisedNearUnit(const Vector4T<S>& q, S n2) {
    const S e = n2 - S(1);
    S scale;
    if (magnitudeBelow(e, S(256) * std::numeric_limits<S>::epsilon())) {
        scale = S(1) - half(e);
        if (sameBits(scale, S(1))) return q;  // scale == 1 (neither is NaN or zero here), on the bits
    } else if (magnitudeBelow(e, S(1e-5))) {
        scale = S(1) - e * (S(0.5) - S(0.375) * e);
    } else {
        scale = S(1) / std::sqrt(n2);
    }
    Vector4T<S> scaled;
    for (uint8_t i = 0; i < 4; ++i) scaled(i) = q(i) * scale;
    return scaled;
}
template <typename S> inline Vector4T<S> normalisedNearUnit(const Vector4T<S>& q) {
    return normalisedNearUnit<S>(q, squaredNorm4(q));
}

// R(q) v for a unit q without forming R: t = 2 u × v, v' = v + w t + u × t (u = vector part).
template <typename S> inline Vector3T<S> rotateByUnit(const Vector4T<S>& q, const Vector3T<S>& v) {
    const S w = q(0), x = q(1), y = q(2), z = q(3);
    S tx = y * v(2) - z * v(1), ty = z * v(0) - x * v(2), tz = x * v(1) - y * v(0);
    tx = twice(tx);  // exact, and cheaper than a multiplication in software float
    ty = twice(ty);
    tz = twice(tz);
    return Vector3T<S>(v(0) + w * tx + (y * tz - z * ty), v(1) + w * ty + (z * tx - x * tz),
                       v(2) + w * tz + (x * ty - y * tx));
}

template <typename S> inline Vector4T<S> fromRotationVectorUnnormalised(const Vector3T<S>& theta) {
    return fromRotationVectorUnnormalised<S>(theta, squaredNorm3(theta));
}

// Rotation angle of q in [0, π] [rad].
template <typename S> inline S angle(const Vector4T<S>& q) {
    using std::abs;
    using std::atan2;
    return S(2) * atan2(q.template tail<3>().norm(), abs(q(0)));
}

// Tait-Bryan angles (roll φ about x, pitch θ about y, yaw ψ about z), intrinsic z-y'-x'':
// R(q) = Rz(ψ) Ry(θ) Rx(φ). With q = q_EB in ENU, ψ is measured counter-clockwise from east.
// Returned as (roll, pitch, yaw) [rad]; pitch is clamped to ±π/2 at gimbal lock.
// roll = atan2(2(w x + y z), 1 − 2(x² + y²)) and yaw = atan2(2(w z + x y), 1 − 2(y² + z²)) have one
// shape, atan2(2(w v_a + y v_{4−a}), 1 − 2(v_a² + y²)) with a = 1 (x) or 3 (z): one loop over the
// two, one copy of the code (the AVR's flash), the same products and sums (× and + commute exactly).
template <typename S> [[gnu::noinline]] inline Vector3T<S> toEulerZYX(const Vector4T<S>& q) {
    const S* v = q.data();  // w, x, y, z
    const S w = v[0], y = v[2];
    Vector3T<S> angles;
    for (uint8_t a = 1; a <= 3; a += 2) {
        angles(a - 1) = std::atan2(S(2) * (w * v[a] + y * v[4 - a]), S(1) - S(2) * (v[a] * v[a] + y * y));
    }
    S sinPitch = S(2) * (w * y - v[3] * v[1]);
    if (sinPitch > S(1)) sinPitch = S(1);
    if (sinPitch < S(-1)) sinPitch = S(-1);
    angles(1) = std::asin(sinPitch);
    return angles;  // (roll, pitch, yaw)
}

// Inverse of toEulerZYX.
template <typename S> inline Vector4T<S> fromEulerZYX(S roll, S pitch, S yaw) {
    const Vector4T<S> qx = fromAxisAngle<S>(Vector3T<S>::UnitX(), roll);
    const Vector4T<S> qy = fromAxisAngle<S>(Vector3T<S>::UnitY(), pitch);
    const Vector4T<S> qz = fromAxisAngle<S>(Vector3T<S>::UnitZ(), yaw);
    return multiply<S>(qz, multiply<S>(qy, qx));
}

}  // namespace quat
}  // namespace strapdown
