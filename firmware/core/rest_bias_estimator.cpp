#include "core/rest_bias_estimator.hpp"

#include <cmath>
#include <limits>

#include "core/low_pass.hpp"

namespace strapdown {

namespace {
constexpr RestDetectionParameters kRestDefaults{};
}  // namespace

template <typename S> RestDetectorT<S>::RestDetectorT() {
    set(kRestDefaults.gyroscopeThreshold, kRestDefaults.accelerometerThreshold, kRestDefaults.minimumTime,
        kRestDefaults.filterTimeConstant, kRestDefaults.gravity);
    reset();
}

template <typename S> RestDetectorT<S>::RestDetectorT(const RestDetectionParameters& parameters) {
    setParameters(parameters);
    reset();
}

template <typename S> void RestDetectorT<S>::setParameters(const RestDetectionParameters& p) {
    set(p.gyroscopeThreshold, p.accelerometerThreshold, p.minimumTime, p.filterTimeConstant, p.gravity);
}

template <typename S>
void RestDetectorT<S>::set(float gyroscopeThreshold, float accelerometerThreshold, float minimumTime,
                           float filterTimeConstant, float gravity) {
    alphaDt_ = S(-1);  // recompute the low-pass coefficient
    const S thG = S(gyroscopeThreshold), thA = S(accelerometerThreshold), g = S(gravity);
    gyroscopeThreshold2_ = thG * thG;
    accelerometerThreshold2_ = thA * thA;
    accelerometerLowPassMin2_ = (g - thA) * (g - thA);
    accelerometerLowPassMax2_ = (g + thA) * (g + thA);
    minimumTime_ = S(minimumTime);
    inverseFilterTimeConstant_ = filterTimeConstant > 0.0f ? S(1) / S(filterTimeConstant) : std::numeric_limits<S>::infinity();
}

template <typename S> void RestDetectorT<S>::reset() {
    gyrLowPass_.setZero();
    accLowPass_.setZero();
    restTime_ = S(0);
    filtersStarted_ = false;
    atRest_ = false;
    alphaDt_ = S(-1);
    alpha_ = S(0);
}

template <typename S> bool RestDetectorT<S>::step(const Vector3& gyr, const Vector3& acc, S dt) {
    if (!filtersStarted_) {
        gyrLowPass_ = gyr;
        accLowPass_ = acc;
        filtersStarted_ = true;
    } else {
        // First-order low-pass, exact discretisation of time constant τ; α is recomputed only when
        // the sample period changes (on a board that timestamps its samples as it reads them, at
        // nearly every step: low_pass.hpp).
        if (dt != alphaDt_) {
            alpha_ = lowPassCoefficient(dt * inverseFilterTimeConstant_);
            alphaDt_ = dt;
        }
        // Per axis, both filters in one loop: the same operations as Eigen's x_lp += α (x − x_lp)
        // (the same values), without its out-of-line expression evaluators (AVR: 550 cycles and
        // 42 B of flash less).
        for (int i = 0; i < 3; ++i) {
            gyrLowPass_(i) += alpha_ * (gyr(i) - gyrLowPass_(i));
            accLowPass_(i) += alpha_ * (acc(i) - accLowPass_(i));
        }
    }
    // The five conditions of rest (header comment), the one a turn fails first (|ω_lp|) first, so
    // that a moving sensor is told apart after one squared norm rather than four: the result of the
    // conjunction does not depend on its order.
    const S thG2 = gyroscopeThreshold2_;
    bool still = squaredNorm3(gyrLowPass_) < thG2;
    if (still) {
        const S accLowPassNorm2 = squaredNorm3(accLowPass_);
        S gyrDeviation[3], accDeviation[3];  // ω − ω_lp, a − a_lp
        for (int i = 0; i < 3; ++i) {
            gyrDeviation[i] = gyr(i) - gyrLowPass_(i);
            accDeviation[i] = acc(i) - accLowPass_(i);
        }
        still = accLowPassNorm2 > accelerometerLowPassMin2_ && accLowPassNorm2 < accelerometerLowPassMax2_ &&
                squaredNorm3(gyrDeviation) < thG2 && squaredNorm3(accDeviation) < accelerometerThreshold2_;
    }
    if (!still) {
        restTime_ = S(0);
        atRest_ = false;
        return false;
    }
    restTime_ += dt;
    atRest_ = restTime_ >= minimumTime_;
    return true;
}

template <typename S> RestBiasEstimatorT<S>::RestBiasEstimatorT() : maximumBias_(S(kRestDefaults.maximumBias)) {
    reset();
}

template <typename S>
RestBiasEstimatorT<S>::RestBiasEstimatorT(const RestDetectionParameters& parameters) : detector_(parameters) {
    maximumBias_ = S(parameters.maximumBias);
    reset();
}

template <typename S> void RestBiasEstimatorT<S>::setParameters(const RestDetectionParameters& parameters) {
    detector_.setParameters(parameters);
    maximumBias_ = S(parameters.maximumBias);
}

template <typename S> void RestBiasEstimatorT<S>::reset() {
    detector_.reset();
    bias_.setZero();
    biasPending_ = false;
    restMean_.reset();
}

template <typename S> bool RestBiasEstimatorT<S>::update(const Vector3& gyr, const Vector3& acc, S dt) {
    if (!detector_.step(gyr, acc, dt)) {
        if (biasPending_) takeMean();  // the mean of the rest that ends is kept
        restMean_.reset();
        return false;
    }
    // Eq. 3 over the whole still period, so the first published mean already spans minimumTime.
    restMean_.addSample(float(gyr(0)), float(gyr(1)), float(gyr(2)));
    const bool atRest = detector_.atRest();
    if (atRest) biasPending_ = true;
    return atRest;
}

template <typename S> void RestBiasEstimatorT<S>::takeMean() const {
    biasPending_ = false;
    float mean[3];
    if (!restMean_.bias(mean)) return;
    const S limit = maximumBias_;
    for (int i = 0; i < 3; ++i) {
        const S b = S(mean[i]);
        bias_(i) = b > limit ? limit : (b < -limit ? -limit : b);
    }
}

template class RestDetectorT<float>;
template class RestDetectorT<double>;
template class RestBiasEstimatorT<float>;
template class RestBiasEstimatorT<double>;

}  // namespace strapdown
