#include "core/rest_bias_estimator.hpp"

#include <cmath>

namespace strapdown {

template <typename S>
RestBiasEstimatorT<S>::RestBiasEstimatorT(const RestDetectionParameters& parameters) : parameters_(parameters) {
    reset();
}

template <typename S> void RestBiasEstimatorT<S>::reset() {
    gyrLowPass_.setZero();
    accLowPass_.setZero();
    bias_.setZero();
    restMean_.reset();
    restTime_ = S(0);
    filtersStarted_ = false;
    atRest_ = false;
}

template <typename S> bool RestBiasEstimatorT<S>::update(const Vector3& gyr, const Vector3& acc, S dt) {
    if (!filtersStarted_) {
        gyrLowPass_ = gyr;
        accLowPass_ = acc;
        filtersStarted_ = true;
    } else {
        // First-order low-pass, exact discretisation of time constant τ.
        const S alpha = S(1) - std::exp(-dt / S(parameters_.filterTimeConstant));
        gyrLowPass_ += alpha * (gyr - gyrLowPass_);
        accLowPass_ += alpha * (acc - accLowPass_);
    }
    const S thG = S(parameters_.gyroscopeThreshold);
    const S thA = S(parameters_.accelerometerThreshold);
    const bool still = (gyr - gyrLowPass_).norm() < thG && gyrLowPass_.norm() < thG &&
                       (acc - accLowPass_).norm() < thA &&
                       std::abs(accLowPass_.norm() - S(parameters_.gravity)) < thA;
    if (!still) {
        restTime_ = S(0);
        atRest_ = false;
        restMean_.reset();
        return false;
    }
    restTime_ += dt;
    // Eq. 3 over the whole still period, so the first published mean already spans minimumTime.
    restMean_.addSample(float(gyr(0)), float(gyr(1)), float(gyr(2)));
    atRest_ = restTime_ >= S(parameters_.minimumTime);
    float mean[3];
    if (atRest_ && restMean_.bias(mean)) {
        const S limit = S(parameters_.maximumBias);
        for (int i = 0; i < 3; ++i) {
            const S b = S(mean[i]);
            bias_(i) = b > limit ? limit : (b < -limit ? -limit : b);
        }
    }
    return atRest_;
}

template class RestBiasEstimatorT<float>;
template class RestBiasEstimatorT<double>;

}  // namespace strapdown
