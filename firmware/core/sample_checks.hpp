// Input checks shared by the estimators: a sample enters a filter only if it is finite and its
// norm lies in the sensor's plausible range (compared squared: no square root per sample).
#pragma once

#include <cstdint>
#include <cstring>

#include "core/quaternion.hpp"

namespace strapdown {

// Finite: the exponent bits are not all ones (IEEE 754 binary32/binary64). A bit test, where
// std::isfinite compiles, without an FPU, to a software comparison of |x| with the largest float.
// By size, not type: avr-gcc's double is binary32 (and avr-gcc 5 has no `if constexpr`). The value
// is taken by value and copied from the local: a copy from a pointer of unknown alignment is a
// call to memcpy on the cores without unaligned loads (RV32: 41 instructions a test, 37 tests per
// AQUA-KF update), from the local it is a register move.
template <unsigned Bytes> struct FloatBits;
template <> struct FloatBits<4> {
    template <typename S> static int32_t signedBits(S x) {
        int32_t bits;
        std::memcpy(&bits, &x, 4);
        return bits;
    }
    template <typename S> static bool finite(S x) { return (uint32_t(signedBits(x)) & 0x7f800000ul) != 0x7f800000ul; }
};
template <> struct FloatBits<8> {
    template <typename S> static int64_t signedBits(S x) {
        int64_t bits;
        std::memcpy(&bits, &x, 8);
        return bits;
    }
    template <typename S> static bool finite(S x) {
        return (uint64_t(signedBits(x)) & 0x7ff0000000000000ull) != 0x7ff0000000000000ull;
    }
};
template <typename S> inline bool isFiniteValue(S x) { return FloatBits<sizeof(S)>::finite(x); }

// Sign tests of a value that is not NaN, on its bits: IEEE 754 orders such values as their bits
// read as sign and magnitude, so x > 0 is "sign clear and not +0" and x ≥ 0 is "sign clear, or
// −0". A soft-float comparison call each otherwise (__gtsf2, __gesf2: ~25 instructions on RV32).
// For NaN they differ from the comparison: callers use them where NaN cannot occur or is refused
// by a finite test as well.
template <typename S> inline bool positiveValue(S x) { return FloatBits<sizeof(S)>::signedBits(x) > 0; }
template <typename S> inline bool notNegativeValue(S x) {
    const auto bits = FloatBits<sizeof(S)>::signedBits(x);
    return bits >= 0 || bits == decltype(bits)(uint64_t(1) << (8 * sizeof(S) - 1));  // −0 = sign bit alone
}

// a > b for a value a that is not NaN and a b ≥ +0 (sign clear, not NaN), on the bits: by the same
// order, every negative a (−0 too) is below such a b. And the smaller of two such values (std::min).
// A soft-float comparison call each otherwise (AVR: __gtsf2 with __fp_cmp, ~70 cycles).
template <typename S> inline bool exceedsNonNegative(S a, S b) {
    return FloatBits<sizeof(S)>::signedBits(a) > FloatBits<sizeof(S)>::signedBits(b);
}
template <typename S> inline S smallerNonNegative(S a, S b) { return exceedsNonNegative(a, b) ? b : a; }

// `count` values finite, by the bit test (Eigen's allFinite subtracts each coefficient from itself:
// a software subtraction per entry on the cores without an FPU). Out of line: one copy of the loop
// for every vector and matrix screened.
template <typename S> [[gnu::noinline]] bool allFiniteValues(const S* values, uint8_t count) {
    for (uint8_t i = 0; i < count; ++i)
        if (!isFiniteValue(values[i])) return false;
    return true;
}

// Every coefficient of a vector or matrix finite.
template <typename M> inline bool allFiniteValues(const M& m) { return allFiniteValues(m.data(), uint8_t(m.size())); }

template <typename S> inline bool allFinite3(const Vector3T<S>& v) { return allFiniteValues(v.data(), 3); }

// Finite, and minimum² ≤ |v|² ≤ maximum² for limits already squared; `norm2` receives |v|² when v
// is finite (for a caller that needs it too).
template <typename S> inline bool squaredNormWithin(const Vector3T<S>& v, S minimum2, S maximum2, S& norm2) {
    if (!allFinite3(v)) return false;
    const S n2 = squaredNorm3(v);
    norm2 = n2;
    return n2 >= minimum2 && n2 <= maximum2;
}

// Finite, and |v|² ≤ maximum² for the limit already squared: no lower bound to test, a sum of
// squares of finite values is never below 0 (nor NaN).
template <typename S> inline bool squaredNormAtMost(const Vector3T<S>& v, S maximum2) {
    return allFinite3(v) && squaredNorm3(v) <= maximum2;
}

// Finite, and minimum ≤ |v| ≤ maximum (the limits squared here: callers that screen every step
// square them once, SampleLimitsT below); `norm2` receives |v|² when v is finite.
template <typename S> inline bool normWithin(const Vector3T<S>& v, float minimum, float maximum, S& norm2) {
    return squaredNormWithin<S>(v, S(minimum) * S(minimum), S(maximum) * S(maximum), norm2);
}

template <typename S> inline bool normWithin(const Vector3T<S>& v, float minimum, float maximum) {
    S norm2;
    return normWithin<S>(v, minimum, maximum, norm2);
}

// out = x², the parameter read through its address: out of line, so that setting parameters (never
// on a step's path) costs the AVR a call with two addresses per square, not two loads of a float,
// a multiplication and a store (about 20 bytes less each). The same product.
template <typename S> [[gnu::noinline]] void setSquare(S& out, const float& x) { out = S(x) * S(x); }

// 1/x² of a deviation scale x that soft-weights a correction, 0 (the weighting off) for x ≤ 0:
// out of line, one copy for the filters' and the magnetic disturbance's scales (AVR: a division's
// and a comparison's call sites each). Set with the parameters, never on a step's path.
template <typename S> [[gnu::noinline]] S inverseSquareOrZero(float x) { return x > 0.0f ? S(1) / (S(x) * S(x)) : S(0); }

// The screening's limits (screenFieldSamples, screenMotionSamples in estimator_common.hpp) as it
// compares them, with |v|²: squared once, when the parameters are set, instead of two
// multiplications per vector and step (the same products: the same decisions). Set from any
// estimator parameter struct that names the limits.
// Not initialised by the default constructor: the filters that hold one set it first thing in
// their constructors (setParameters), and zeros stored before that would be code for nothing
// (AVR: ~50 B of flash).
template <typename S> struct SampleLimitsT {
    S minimumAcceleration2, maximumAcceleration2;
    S minimumMagneticField2, maximumMagneticField2;
    S maximumAngularRate2;
    float maximumTimeStep;

    SampleLimitsT() = default;
    template <typename Parameters> explicit SampleLimitsT(const Parameters& p) { set(p); }
    template <typename Parameters> void set(const Parameters& p) {
        setSquare(minimumAcceleration2, p.minimumAcceleration);
        setSquare(maximumAcceleration2, p.maximumAcceleration);
        setSquare(minimumMagneticField2, p.minimumMagneticField);
        setSquare(maximumMagneticField2, p.maximumMagneticField);
        setSquare(maximumAngularRate2, p.maximumAngularRate);
        maximumTimeStep = p.maximumTimeStep;
    }
};

// Finite, positive and not above the limit. dt > 0 by its bits (dt is finite there); dt ≤ maximum
// stays a comparison (the limit may be anything a parameter can be).
template <typename S> inline bool timeStepValid(S dt, float maximum) {
    return isFiniteValue(dt) && positiveValue(dt) && dt <= S(maximum);
}

}  // namespace strapdown
