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
template <typename S> Vector4T<S> toNedFrd(const Vector4T<S>& qEnuFlu) {
    const S h = S(0.70710678118654752440);
    const S w = qEnuFlu(0), x = qEnuFlu(1), y = qEnuFlu(2), z = qEnuFlu(3);
    return Vector4T<S>(-h * (w + z), -h * (x + y), h * (y - x), h * (z - w));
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
