// The coefficient of a first-order low-pass y += α (x − y), discretised exactly for a step Δt and a
// time constant τ: α = 1 − exp(−Δt/τ). Formed from x = Δt/τ (Δt times 1/τ kept by the caller, no
// division), without exp() where x is small, as it is for every low-pass of the estimators (Δt of
// 5–40 ms; τ of 0.5 s and more): a board timestamps its samples as it reads them, so Δt differs
// by some microseconds at every step, and each step forms α anew (an AVR's exp() and the division
// Δt/τ: ~2,500 cycles; this: ~1,200).
#pragma once

namespace strapdown {

// 1 − e^(−x) for x ≥ 0 (x = +∞: 1). In float, for |x| < 0.1, its Taylor series in Horner's form,
// to x³, x⁴ or x⁵ as x needs: the remainder is under 1.4e-8 of α ≈ x, a quarter of float's
// rounding unit (tests/core/test_low_pass.cpp holds it to exp() in double). In double (the
// host's), exp() itself. Out of line (low_pass.cpp): one copy for the three low-passes that call it.
template <typename S> S lowPassCoefficient(S x);

extern template float lowPassCoefficient<float>(float);
extern template double lowPassCoefficient<double>(double);

}  // namespace strapdown
