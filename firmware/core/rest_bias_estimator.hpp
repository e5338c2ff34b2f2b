// Rest detection and the gyroscope bias measured at rest: the seed's eq. 3 (bias = mean of N
// stationary samples) applied on line, every time the sensor is found still, so the bias that a
// factory or bench calibration left behind (and its drift with temperature) keeps being removed.
//
// Rest: for at least `minimumTime`, the gyroscope and the accelerometer stay within thresholds
// of their own first-order low-pass values (no vibration, no taps), the low-passed angular rate is
// small (no slow turn mistaken for bias) and the low-passed specific force is near g (no
// sustained acceleration). While at rest the bias is the mean of the still period's gyroscope
// samples (eq. 3), limited to ±maximumBias; it is kept when motion resumes.
#pragma once

#include "core/compensation.hpp"
#include "core/quaternion.hpp"

namespace strapdown {

struct RestDetectionParameters {
    float gyroscopeThreshold = 0.035f;     // rad/s (2 °/s): |ω − ω_lp| and |ω_lp| below this
    float accelerometerThreshold = 0.5f;   // m/s²: |a − a_lp| and | |a_lp| − g | below this
    float minimumTime = 1.5f;              // s: stillness needed before the sensor counts as at rest
    float filterTimeConstant = 0.5f;       // s: time constant of the low-pass filters
    float maximumBias = 0.035f;            // rad/s: the estimate is clipped to this
    float gravity = 9.80665f;              // m/s²
};

// The rest detection alone (the header comment's five conditions), for a caller that needs no
// bias (the gyroscope calibration's stillness check, the MEKF, which estimates the bias in its
// state): it carries none of the bias state.
template <typename Scalar> class RestBiasEstimatorT;

template <typename Scalar> class RestDetectorT {
public:
    using Vector3 = Vector3T<Scalar>;

    // The defaults of RestDetectionParameters, taken field by field from a constexpr instance so
    // that avr-gcc keeps no RAM (.data) image of the struct to copy from.
    RestDetectorT();
    explicit RestDetectorT(const RestDetectionParameters& parameters);
    void setParameters(const RestDetectionParameters& parameters);
    // The same, field by field: a filter that names them in its own parameters passes them as they
    // are, without a RestDetectionParameters built for the call (AVR: ~150 B of copies).
    void set(float gyroscopeThreshold, float accelerometerThreshold, float minimumTime, float filterTimeConstant,
             float gravity);

    // One sample of calibrated ω [rad/s] and a [m/s²], Δt [s] (all already checked finite).
    // Returns whether the sensor is at rest after this sample.
    bool update(const Vector3& gyr, const Vector3& acc, Scalar dt) {
        step(gyr, acc, dt);
        return atRest_;
    }
    void reset();

    bool atRest() const { return atRest_; }
    Scalar restTime() const { return restTime_; }  // s, of the current still period

private:
    template <typename> friend class RestBiasEstimatorT;
    // update() returning whether this sample is still (the rest time grows), which the bias's mean
    // follows; atRest() says whether the stillness has lasted minimumTime.
    bool step(const Vector3& gyr, const Vector3& acc, Scalar dt);

    Scalar gyroscopeThreshold2_;        // thresholds squared, from the parameters once
    Scalar accelerometerThreshold2_;
    Scalar accelerometerLowPassMin2_;  // (g − threshold)²
    Scalar accelerometerLowPassMax2_;  // (g + threshold)²
    Scalar minimumTime_;               // s
    Scalar inverseFilterTimeConstant_;  // 1/τ, 1/s (τ ≤ 0: +∞, each sample as it is)
    Vector3 gyrLowPass_;
    Vector3 accLowPass_;
    Scalar restTime_;
    Scalar alphaDt_;  // the Δt alpha_ was computed for
    Scalar alpha_;    // low-pass coefficient 1 − exp(−Δt/τ) (low_pass.hpp)
    bool filtersStarted_;
    bool atRest_;
};

// The rest detection and the bias measured at rest (eq. 3).
template <typename Scalar> class RestBiasEstimatorT {
public:
    using Vector3 = Vector3T<Scalar>;

    RestBiasEstimatorT();  // the defaults, without a RAM image of them (as RestDetectorT())
    explicit RestBiasEstimatorT(const RestDetectionParameters& parameters);
    void setParameters(const RestDetectionParameters& parameters);

    // One sample of calibrated ω [rad/s] and a [m/s²], Δt [s] (all already checked finite).
    // Returns whether the sensor is at rest after this sample.
    bool update(const Vector3& gyr, const Vector3& acc, Scalar dt);
    void reset();

    bool atRest() const { return detector_.atRest(); }
    // rad/s; zero until the first rest. The mean is taken when asked for (or when the rest ends),
    // so a caller that never asks (the MEKF measures the bias itself) pays no division per sample.
    const Vector3& bias() const {
        if (biasPending_) takeMean();
        return bias_;
    }
    Scalar restTime() const { return detector_.restTime(); }  // s, of the current still period

private:
    void takeMean() const;

    RestDetectorT<Scalar> detector_;
    Scalar maximumBias_;  // rad/s
    mutable Vector3 bias_;
    mutable bool biasPending_;    // restMean_ has samples that bias_ does not show yet
    GyroBiasEstimator restMean_;  // eq. 3 over the current rest period
};

using RestBiasEstimator = RestBiasEstimatorT<float>;

extern template class RestDetectorT<float>;
extern template class RestDetectorT<double>;
extern template class RestBiasEstimatorT<float>;
extern template class RestBiasEstimatorT<double>;

}  // namespace strapdown
