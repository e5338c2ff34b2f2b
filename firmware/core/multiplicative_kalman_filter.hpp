// MEKF: error-state multiplicative Kalman filter with gyroscope-bias estimation and disturbance
// rejection, the seed's "future work" (Markley, "Attitude Error Representations for Kalman
// Filtering", J. Guidance 26(2), 2003; Markley & Crassidis, "Fundamentals of Spacecraft Attitude
// Determination and Control", 2014, section 6.2).
//
//   nominal state  q = q_EB (Hamilton, w x y z, body → ENU earth), b = gyroscope bias [rad/s]
//   error state    δx = (δθ, δb), q_true = exp(δθ/2) ⊗ q: δθ is a small rotation in the *earth*
//                  frame, so δθ_z is the heading error and (δθ_x, δθ_y) the inclination error
//   prediction     q ← q ⊗ exp((ω − b) Δt / 2);  Φ = [[I, −R(q) Δt], [0, I]]
//                  P ← Φ P Φᵀ + diag(σ_ω² Δt² + κ² |θ|², σ_ω² Δt² + κ² |θ|², σ_ω² Δt², σ_b² Δt I),
//                  θ = (ω − b) Δt, κ the gyroscope's scale-factor error (inclination only, see the .cpp)
//   accelerometer  f = low-pass (τ_a) of R(q) a, the specific force in the earth frame, so that
//                  linear accelerations that come and go average out while gravity stays (VQF's
//                  idea, Laidig & Seel, Information Fusion 91, 2023); when a correction turns the
//                  estimate, f is turned with it. ν = f̂ × e_z = (f̂_y, −f̂_x): the tilt error,
//                  saturating as sin θ; H = [I₂ 0]; R_a = σ_a² / |a|² (1 + (Δ/δ_a)²),
//                  Δ = | |a| − g | (a direction is as uncertain as its disturbance over its length)
//   magnetometer   ν = sin ψ = l_x / |l_h|, l = R(q) m: the rotation about up that turns the
//                  field's horizontal part onto north; H = e_z of δθ; R_m = σ_m² / |l_h|² × the
//                  disturbance factor of magnetic_disturbance.hpp. The gain's inclination rows
//                  are zero, so the field can only ever change heading (and, when undisturbed, the
//                  bias); the covariance update is then the Joseph form, valid for any gain
//   rest           while rest_bias_estimator.hpp detects rest: ω = b + noise, H = [0 I], σ_rest;
//                  one axis a step in turn, the mean of its n ≤ 3 readings, R = σ_rest² / n;
//                  the tilt then one axis a step too, x and y in turn, each with R_a / 2
//   reset          q ← exp(δθ̂/2) ⊗ q, b ← b + δb̂ (clipped to ±b_max), δx̂ ← 0
//
// Measurements are processed as scalars (their noises are independent), so no matrix is
// inverted. The bias is protected from what would corrupt it: an innovation beyond 3 σ (an
// outlier: a tap, a swing, a magnet) and any accelerometer sample whose norm is off g by more
// than a threshold may still correct the attitude, never the bias; and without a magnetometer,
// heading and the bias along the vertical are unobservable, so the tilt corrections leave both
// alone. The heading variance is capped at π².
//
// Rules kept on every step (as AQUA-KF): no sample that is not finite, not positive or out of
// range enters the state (skipped, with a flag, estimator_flags.hpp); |q| = 1; P symmetric
// positive definite. No heap, no exceptions; Scalar = float on devices, double for reference.
#pragma once

#include <cstdint>

#include "core/estimator_flags.hpp"
#include "core/magnetic_disturbance.hpp"
#include "core/quaternion.hpp"
#include "core/rest_bias_estimator.hpp"
#include "core/sample_checks.hpp"

namespace strapdown {

// Settings, plain data (trivially copyable) so the firmware can store them and the host can set
// them one by one. The defaults (their values: kDefaults in the .cpp, in the members' order) are
// copied in by the constructor from one constant image, kept in flash on the AVR: 25 float stores,
// as default member initialisers compile, cost 442 bytes of the ATmega328P's code.
struct MultiplicativeKalmanFilterParameters {
    MultiplicativeKalmanFilterParameters();
    float gyroscopeNoise;                     // σ_ω, rad/s: white noise (and unmodelled drift) of one sample
    float biasRandomWalk;                     // σ_b, rad/s/√s: how fast the bias may wander
    float initialBiasSigma;                   // rad/s: bias uncertainty at start (0.6 °/s)
    float initialTiltSigma;                   // rad: inclination uncertainty after AQUA initialisation
    float initialHeadingSigma;                // rad: heading uncertainty after AQUA initialisation
    float accelerometerNoise;                 // σ_a, m/s²: of the low-passed specific force
    float accelerometerTimeConstant;          // τ_a, s: low-pass of the earth-frame specific force; 0 = off
    float accelerationDeviationScale;         // δ_a, m/s²: R_a grows by (1 + (Δ/δ_a)²); 0 = off
    float motionBiasAccelerationThreshold;    // m/s²: only | |a| − g | below this teaches the bias
    float magnetometerNoise;                  // σ_m, µT
    float magneticNormDeviationScale;         // δ_|m|, µT (magnetic_disturbance.hpp); 0 = off
    float magneticDipDeviationScale;          // δ_dip, rad; 0 = off (see magnetic_disturbance.hpp)
    float magneticReferenceTimeConstant;      // τ_ref, s
    float restGyroscopeNoise;                 // σ_rest, rad/s: gyroscope noise when still
    float restGyroscopeThreshold;             // rad/s, see rest_bias_estimator.hpp
    float restAccelerometerThreshold;         // m/s²
    float restMinimumTime;                    // s
    float maximumGyroscopeBias;               // rad/s: the bias estimate is clipped to this
    float gravity;                            // g, m/s²
    float maximumAngularRate;                 // rad/s: faster ω is rejected
    float minimumAcceleration;                // m/s²: a shorter a (free fall) gives no correction
    float maximumAcceleration;                // m/s²
    float minimumMagneticField;               // µT
    float maximumMagneticField;               // µT
    float maximumTimeStep;                    // s
};

template <typename Scalar> class MultiplicativeKalmanFilterT {
public:
    using Vector3 = Vector3T<Scalar>;
    using Vector4 = Vector4T<Scalar>;
    using Matrix6 = Eigen::Matrix<Scalar, 6, 6>;
    using Vector6 = Eigen::Matrix<Scalar, 6, 1>;

    explicit MultiplicativeKalmanFilterT(
        const MultiplicativeKalmanFilterParameters& parameters = MultiplicativeKalmanFilterParameters());

    // Takes effect from the next step; the state is kept.
    void setParameters(const MultiplicativeKalmanFilterParameters& parameters);

    // 9D step: ω [rad/s], a [m/s²], m [µT], Δt [s]. Returns the step's flags.
    uint16_t update(const Vector3& gyr, const Vector3& acc, const Vector3& mag, Scalar dt);
    // 6D step (no magnetometer).
    uint16_t update(const Vector3& gyr, const Vector3& acc, Scalar dt);

    // Forget attitude and bias; the next valid accelerometer (and magnetometer) sample re-initialises.
    void reset();
    // Sets the attitude (normalised), keeps bias and P. Refused when q is not finite or zero.
    bool setQuaternion(const Vector4& q);

    bool initialized() const { return state_.initialized; }
    const Vector4& quaternion() const { return state_.q; }
    Vector3 eulerAngles() const { return quat::toEulerZYX<Scalar>(state_.q); }  // (roll, pitch, yaw), rad
    const Vector3& gyroscopeBias() const { return state_.b; }                   // rad/s
    const Matrix6& covariance() const { return state_.P; }  // of (δθ_E [rad], δb [rad/s])
    uint16_t flags() const { return state_.flags; }
    bool atRest() const { return rest_.atRest(); }

private:
    // tests/core/test_multiplicative_kalman_filter.cpp: the prediction and the scalar update
    // against their textbook matrix forms.
    template <typename> friend struct MultiplicativeKalmanFilterInternals;

    struct Coefficients {  // derived from the parameters once
        Scalar gyroscopeVariance;
        Scalar biasVariancePerSecond;
        Scalar accelerometerVariance;  // σ_a², m²/s⁴ (R_a = σ_a² / |a|², rad²)
        Scalar inverseDeviationScaleSquared;
        Scalar inverseAccelerometerTimeConstant;  // 1/τ_a, 1/s; −1: the low-pass off (τ_a ≤ 0)
        Scalar magnetometerVariance;  // µT²
        Scalar restVariance;
        // The parameters that the update reads as they are (the filter keeps no copy of the
        // whole parameter struct: 100 B of the ATmega328P's RAM, held by the settings already).
        Scalar initialTiltSigma;
        Scalar initialHeadingSigma;
        Scalar initialBiasSigma;
        Scalar gravity;
        Scalar motionBiasAccelerationThreshold;
        Scalar maximumGyroscopeBias;
    };
    struct State {
        Vector4 q;
        Vector3 b;
        Matrix6 P;
        Vector6 dx;  // error-state estimate of the current step, injected at its end
        bool corrected;      // dx is not zero: a correction of this step has been made
        Scalar noiseDt;      // the Δt the prediction's coefficients below were formed for
        Scalar attitudeNoise;  // σ_ω² Δt²
        Scalar minusHalfDt;    // −Δt/2
        Scalar biasNoise;      // σ_b² Δt
        Vector3 accLowPass;  // low-passed specific force in the earth frame, m/s²
        Scalar accAlphaDt;   // the Δt accAlpha was computed for
        Scalar accAlpha;     // 1 − exp(−Δt/τ_a)
        bool accLowPassValid;
        bool initialized;
        uint16_t flags;
        Vector3 restSum;    // at rest: each axis's gyroscope readings since its last correction, summed
        uint8_t restSteps;  // at rest: 0–5 over the first six steps, then 6–11 in turn; mod 3 the bias axis
                            // corrected next, its parity the tilt axis (step())
    };

    uint16_t step(const Vector3& gyr, const Vector3& acc, const Vector3* mag, Scalar dt);
    bool initialise(const Vector3& acc, const Vector3* mag);
    Scalar predictAttitude(const Vector3& gyr, Scalar dt);  // q ← q ⊗ exp((ω − b) Δt / 2); returns |θ|²
    void predictCovariance(const Matrix3T<Scalar>& R, Scalar dt, Scalar theta2);
    enum TiltAxes : uint8_t { kTiltAxisX = 1, kTiltAxisY = 2, kBothTiltAxes = 3 };
    uint16_t correctTilt(const Matrix3T<Scalar>& R, const Vector3& acc, Scalar acc2, Scalar dt, bool withoutHeading,
                         uint8_t axes);
    uint16_t correctHeading(const Matrix3T<Scalar>& R, const Vector3& mag, Scalar mag2, Scalar dt);
    void correctBiasAtRest(const Vector3& gyr);
    void endRest();
    // scalarUpdate's options, bits of one byte rather than three bools: on the AVR all its
    // arguments then travel in registers (the seventh went on the stack at each call).
    enum UpdateOption : uint8_t { kHeadingOnly = 1, kKeepBias = 2, kOutlierTest = 4 };
    bool scalarUpdate(uint8_t index, Scalar innovation, Scalar variance, uint8_t options, const Vector3* fixedBiasDirection);
    // ν² > 9 s, the innovation beyond 3 σ (s its variance), without the two soft-float products and
    // the comparison when the exponents settle it. With |ν| < 2^(eν + 1) and, s normal, s ≥ 2^es:
    // ν² < 2^(2 eν + 2) ≤ 8 s < 9 s whenever 2 eν + 2 ≤ es + 3, and then so for the rounded products
    // too (rounding is monotonic, 2^(2 eν + 2) and 9 × 2^es are exact): not an outlier. Otherwise
    // (|ν| beyond ~1.4 σ, or s not a normal positive number) the products decide, as before.
    // On the biased exponents E = e + bias: 2 Eν ≤ Es + bias + 1, read in the top 16 bits of each
    // value, where the exponent field is E × 2^7 (float) or E × 2^4 (double): 2 X ≤ Y + 2^14 with
    // X, Y the fields in place (bias + 1 = 2^7, 2^10). Zero and subnormal ν (E = 0, below
    // 2^(1 − bias)) satisfy the bound as written. 16-bit integers: a few instructions on the AVR.
    [[gnu::always_inline]] static bool beyondThreeSigma(Scalar nu, Scalar s) {
        constexpr uint8_t kLowBits = 8 * sizeof(Scalar) - 16;
        constexpr unsigned kExponentField = sizeof(Scalar) == 4 ? 0x7f80u : 0x7ff0u;
        // The top 16 bits (of a negative value's shift too: its sign extension is cut off).
        const unsigned nuTop = uint16_t(FloatBits<sizeof(Scalar)>::signedBits(nu) >> kLowBits);
        const unsigned sTop = uint16_t(FloatBits<sizeof(Scalar)>::signedBits(s) >> kLowBits);
        const unsigned sExponent = sTop & kExponentField;
        const bool sNormalPositive = sTop < 0x8000u && sExponent != 0 && sExponent != kExponentField;
        if (sNormalPositive && 2u * (nuTop & kExponentField) <= sExponent + 0x4000u) return false;
        return nu * nu > Scalar(9) * s;
    }
    void inject();
    void turnLowPass(const Vector4& correction, bool firstOrder);
    bool stateFinite() const;

    SampleLimitsT<Scalar> limits_;  // the screening's limits, squared once (sample_checks.hpp)
    Coefficients coefficients_;
    State state_;
    RestDetectorT<Scalar> rest_;  // the bias is the state's: the detector's mean is not needed
    MagneticDisturbanceT<Scalar> magneticDisturbance_;
};

using MultiplicativeKalmanFilter = MultiplicativeKalmanFilterT<float>;

extern template class MultiplicativeKalmanFilterT<float>;
extern template class MultiplicativeKalmanFilterT<double>;

}  // namespace strapdown
