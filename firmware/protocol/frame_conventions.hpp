// The one place where Strapdown's frames meet MAVLink's (firmware/protocol/CONVENTIONS.md, Attitude
// and frames).
//
//   Strapdown: q_EB rotates the board frame B into East-North-Up; the board frame is the IMU
//              board's axes, x forward, y left, z up (FLU) when the board lies flat.
//   MAVLink:   attitude quaternions rotate the body frame Forward-Right-Down (FRD) into
//              North-East-Down (NED); rates are in FRD; yaw is clockwise from north.
//
//   q_NED,FRD = q_NED←ENU ⊗ q_EB ⊗ q_FLU←FRD
//   q_NED←ENU = (0, 1/√2, 1/√2, 0): a half turn about the north-east diagonal (x↔y, z → −z)
//   q_FLU←FRD = (0, 1, 0, 0):      a half turn about x (y → −y, z → −z)
#pragma once

#include "core/quaternion.hpp"

namespace strapdown {

// The product above written out: with q_EB = (w, x, y, z),
//   q_EB ⊗ (0, 1, 0, 0)           = (−x, w, z, −y)
//   (0, h, h, 0) ⊗ (−x, w, z, −y) = (−h(w + z), −h(x + y), h(y − x), h(z − w)),   h = 1/√2,
// 4 multiplications and 4 additions instead of two general products' 32 and 24 (on an AVR without
// a floating-point unit, some 14,000 cycles per sample for ATTITUDE and ATTITUDE_QUATERNION).
// toNedFrdByProducts is the formula as written; tests/app/test_frame_conventions.cpp holds them equal.
// As a loop over the four components, each h·(±q[3−a] − q[a]) (a = 0, 1, 1, 0; the other's sign −,
// −, +, +): −h(w + z) = h(−z − w) and the rest are the same floats (negation and the order of an
// addition's operands are exact), and one subtraction and one multiplication in the program instead
// of four each (on the AVR each a libgcc call with its operands loaded: 180 bytes less).
template <typename S> Vector4T<S> toNedFrd(const Vector4T<S>& qEnuFlu) {
    const S h = S(0.70710678118654752440);
    Vector4T<S> q;
    for (int i = 0; i < 4; ++i) {
        const int a = i < 2 ? i : 3 - i;
        const S other = i < 2 ? -qEnuFlu(3 - a) : qEnuFlu(3 - a);
        q(i) = h * (other - qEnuFlu(a));
    }
    return q;
}

template <typename S> Vector4T<S> toNedFrdByProducts(const Vector4T<S>& qEnuFlu) {
    const S h = S(0.70710678118654752440);
    const Vector4T<S> nedFromEnu(S(0), h, h, S(0));
    const Vector4T<S> fluFromFrd(S(0), S(1), S(0), S(0));
    return quat::multiply<S>(nedFromEnu, quat::multiply<S>(qEnuFlu, fluFromFrd));
}

template <typename S> Vector3T<S> toFrd(const Vector3T<S>& vFlu) { return Vector3T<S>(vFlu(0), -vFlu(1), -vFlu(2)); }

template <typename S> Vector3T<S> toNed(const Vector3T<S>& vEnu) { return Vector3T<S>(vEnu(1), vEnu(0), -vEnu(2)); }

}  // namespace strapdown
