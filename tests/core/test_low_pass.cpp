#include <doctest/doctest.h>

#include <cmath>
#include <initializer_list>
#include <limits>

#include "core/low_pass.hpp"

using namespace strapdown;

TEST_CASE("the low-pass coefficient is 1 - exp(-x) to float's rounding, without exp() for small x") {
    // Over the series' range, densely and at its ends, against 1 − e^(−x) in double (expm1: exact
    // for small x): within one float ulp of the exact value, as good as float's own exp() gives.
    int checked = 0, worseThanExp = 0;
    for (double x = 1e-7; x < 0.1; x *= 1.0007, ++checked) {
        const float xf = float(x);
        const double exact = -std::expm1(-double(xf));
        const float series = lowPassCoefficient(xf);
        const float viaExp = 1.0f - std::exp(-xf);
        const double ulp = std::nextafter(float(exact), 1.0f) - float(exact);
        CHECK(std::abs(series - exact) <= ulp);
        worseThanExp += std::abs(series - exact) > std::abs(viaExp - exact);
    }
    CHECK(checked > 19000);
    CHECK(worseThanExp < checked / 10);  // mostly as close as exp(), often closer (1 − e^(−x) cancels)
    // Beyond the series' range, exp() itself, bit for bit; τ ≤ 0 (x = +∞): each sample as it is.
    for (float x : {0.1f, 0.25f, 1.0f, 7.5f}) CHECK(lowPassCoefficient(x) == 1.0f - std::exp(-x));
    CHECK(lowPassCoefficient(std::numeric_limits<float>::infinity()) == 1.0f);
    CHECK(lowPassCoefficient(0.0f) == 0.0f);
    // In double, exp() always (the host's filters).
    for (double x : {1e-5, 0.004, 0.05}) CHECK(lowPassCoefficient(x) == 1.0 - std::exp(-x));
}
