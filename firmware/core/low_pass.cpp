#include "core/low_pass.hpp"

#include <cmath>

#include "core/quaternion.hpp"

namespace strapdown {

template <typename S> S lowPassCoefficient(S x) {
    // The series as far as α needs it: its remainder after the x^n term, below x^(n+1)/(n+1)!,
    // stays under 1.4e-8 of α ≈ x (a quarter of float's rounding unit) to x³ for |x| < 2^-8 (the
    // field reference's 30 s at 50 Hz), to x⁴ for |x| < 2^-6 (τ_a = 3 s), to x⁵ for |x| < 0.1 (the
    // rest detector's 0.5 s). The bounds compared on the bits (quaternion.hpp; NaN is above them).
    if (sizeof(S) == sizeof(float) && magnitudeBelow(x, S(0.1))) {
        if (magnitudeBelow(x, S(1.0 / 256))) return x * (S(1) + x * (S(-0.5) + x * S(1.0 / 6)));
        const S fromX3 = S(1.0 / 6) + x * (S(-1.0 / 24) + (magnitudeBelow(x, S(1.0 / 64)) ? S(0) : x * S(1.0 / 120)));
        return x * (S(1) + x * (S(-0.5) + x * fromX3));
    }
    return S(1) - std::exp(-x);
}

template float lowPassCoefficient<float>(float);
template double lowPassCoefficient<double>(double);

}  // namespace strapdown
