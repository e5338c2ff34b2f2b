// Input checks shared by the estimators: a sample enters a filter only if it is finite and its
// norm lies in the sensor's plausible range (compared squared: no square root per sample).
#pragma once

#include <cmath>

#include "core/quaternion.hpp"

namespace strapdown {

template <typename S> inline bool allFinite3(const Vector3T<S>& v) {
    return std::isfinite(v(0)) && std::isfinite(v(1)) && std::isfinite(v(2));
}

// Finite, and minimum ≤ |v| ≤ maximum.
template <typename S> inline bool normWithin(const Vector3T<S>& v, float minimum, float maximum) {
    if (!allFinite3(v)) return false;
    const S n2 = v.squaredNorm();
    return n2 >= S(minimum) * S(minimum) && n2 <= S(maximum) * S(maximum);
}

// Finite, positive and not above the limit.
template <typename S> inline bool timeStepValid(S dt, float maximum) {
    return std::isfinite(dt) && dt > S(0) && dt <= S(maximum);
}

}  // namespace strapdown
