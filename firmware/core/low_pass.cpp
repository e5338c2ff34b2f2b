#include "core/low_pass.hpp"

#include <cmath>

namespace strapdown {

template <typename S> S lowPassCoefficient(S x) {
    if (sizeof(S) == sizeof(float) && x < S(0.1) && x > S(-0.1)) {
        return x * (S(1) + x * (S(-0.5) + x * (S(1.0 / 6) + x * (S(-1.0 / 24) + x * S(1.0 / 120)))));
    }
    return S(1) - std::exp(-x);
}

template float lowPassCoefficient<float>(float);
template double lowPassCoefficient<double>(double);

}  // namespace strapdown
