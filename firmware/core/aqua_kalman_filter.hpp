// AQUA-KF: the linear Kalman filter on the attitude quaternion with AQUA as its measurement
// (Valenti, Dryanovski & Xiao, "A Linear Kalman Filter for MARG Orientation Estimation Using the
// Algebraic Quaternion Algorithm", IEEE TIM 65(2):467-481, 2016; the seed's eqs. 5-9).
//
//   state        x_k = q_EB (Hamilton, w x y z, body → ENU earth; see quaternion.hpp)
//   prediction   x⁻ = A_k x⁺                          (eq. 5)  A_k = [exp((ω − b) Δt / 2)]_R, exact
//                P⁻ = A_k P⁺ A_kᵀ + Q_k               (eq. 6)  Q_k = (Δt/2)² Ξ(q) Σ_ω Ξ(q)ᵀ
//   measurement  z_k = AQUA(a, f), C_k = I
//                R_k = J_a Σ_a J_aᵀ + J_f Σ_f J_fᵀ, no information along z_k (noise through AQUA)
//   correction   K = P⁻ (P⁻ + R_k)⁻¹                  (eq. 7)
//                x⁺ = x⁻ + K (z_k − x⁻)               (eq. 8), then normalised
//                P⁺ = (I − K) P⁻                      (eq. 9)
//
// How it is computed (the same filter, each step tested against the formulas above; the cost per
// update fell from 216,000 to 60,600 instructions on RV32IMC (9D), 429,000 to 89,700 cycles on
// the ATmega2560 (6D), measured with tests/bench/rv32_bench.py and tests/avr/bench_avr.py; where
// they go: tests/bench/rv32_profile.py):
//   * R_k without Jacobians. AQUA's z fixes two things: R(z) â = up and R(z) f in the north-up
//     plane. To first order, z = exp(E/2) ⊗ z_true with earth-frame errors E_east, E_north (tilt)
//     of variance σ_a²/|a|² each and E_up = γ E_north + η (heading), γ = l_z/l_h the slope of the
//     field levelled by a, var η = σ_f²/l_h². With h_i = e_i ⊗ z (e_i the earth axes as pure
//     quaternions) and z, an orthonormal basis, R_k = ¼ Σ (that covariance) h_i h_jᵀ exactly
//     (test_aqua.cpp: 5e-15 relative against the Jacobians, any attitude and samples).
//   * Eqs. 7-9 as three scalar updates. In that basis C_k = I is three measurements h_iᵀ z = 0 of
//     h_iᵀ x; with y_up − (s/t) y_north for the correlated pair (t, s their noise (co)variances,
//     the floor included) they are independent, and independent scalar measurements taken one after
//     the other are the batch update exactly: per update P h, one reciprocal, P − k (Ph)ᵀ on the
//     upper triangle; no 4×4 solve, no Joseph products (test_aqua_kalman_filter.cpp: 4e-13° and
//     1e-14 in P against the matrix form, 9D and 6D). The standard form of eq. 9 is kept symmetric
//     by construction and stays positive definite (the 10⁷-step float test). Only P̃'s upper
//     triangle (10 coefficients) is kept and computed; covariance() mirrors it. About 42
//     multiplications per scalar update, 126 of the step's ~340 on RV32IMC.
//   * A P Aᵀ never formed. [u]_R [v]_R = [v ⊗ u]_R, so for the frame c that the gyroscope alone
//     turns (c ← c ⊗ δq), P̃ = [c]_Rᵀ P [c]_R and x̃ = x ⊗ c* do not move in eq. 5-6: the filter keeps
//     those, adds Q̃ = (Δt/2)² σ_ω² (I − x̃ x̃ᵀ), and takes the correction there (the samples turned
//     into c; AQUA of them is z ⊗ c*, the attitude two vectors fix not depending on the frame
//     they are given in). x = x̃ ⊗ c once per step. AQUA's quaternion is used unnormalised (its
//     scale n² multiplies the noise variances instead): no division or square root but its two.
//
// Where this differs from the paper, and why (each measured on the BROAD dev set, README):
//   * No information along z_k. AQUA's output is a unit quaternion, so R from the Jacobians is zero
//     along z_k itself; the filter would take that direction as exact, and for a large innovation it
//     has a sizeable tangent part at x⁻ that gets pulled hard (mean BROAD error 45.7° before any
//     tuning). The seed gave z_k unit variance (9.8°); here the direction is left out of the
//     measurement: one step differs from the seed's by < 1% of its correction (test), BROAD 9D
//     dev/dev-CV 1.92/1.92° → 1.91/1.91°, 6D unchanged at 5.69/5.71°.
//   * The field f. Valenti levels the magnetometer with the accelerometer's tilt; with the steep
//     dip of most places (BROAD: 71°) every accelerometer disturbance then turns into a heading
//     error about three times larger. Here f is the unit horizontal direction of the measured field
//     in the *predicted* earth frame, expressed in the body frame, with variance σ_m²/|m_h|²: the
//     magnetometer corrects heading only and the accelerometer tilt only
//     (levelFieldWithPrediction = false gives the paper's form).
//   * Gyroscope bias b from rest (seed eq. 3 applied on line, rest_bias_estimator.hpp): the paper's
//     filter has no bias state, so a 0.5 °/s residual bias (BROAD's IMU has it) is a constant
//     heading pull; measuring it whenever the sensor is still removes most of it.
//   * Disturbance weighting. Σ_a is inflated by (1 + max(Δ², ⟨Δ²⟩)/δ_a²), Δ = |a| − g (linear
//     acceleration, taps, vibration; a soft form of the adaptive gain of Valenti et al. 2015,
//     Sensors 15(8), section 5.1), where ⟨Δ²⟩ is Δ² low-passed with τ_a: a motion that keeps the
//     specific force off g keeps the accelerometer's trust low for as long, not only on the
//     samples whose norm happens to be off (issue 16). Σ_f is inflated by the magnetic disturbance factor of
//     magnetic_disturbance.hpp (field norm and dip against a slowly learned reference).
//
//   * The accelerometer AQUA sees is the specific force low-passed (τ_a) in a non-rotating frame:
//     ā ← R(δq)ᵀ ā + α (a − R(δq)ᵀ ā), δq the step's gyroscope rotation (eq. 5), α = 1 − e^(−Δt/τ_a),
//     so ā is in body axes but averages what is fixed in inertial space. Gravity is; linear
//     accelerations that come and go, and a centripetal acceleration whose direction turns with
//     the body (a turntable, a swing), average out. The paper feeds AQUA the raw sample, which
//     under sustained acceleration it takes for gravity: BROAD's held-out fast-translation trials
//     reached 9–11° inclination error, a 2 g turntable converges on a 63° tilt. The MEKF low-passes
//     the same way (VQF's idea, Laidig & Seel, Information Fusion 91, 2023). τ_a = 0 is the paper's.
//     (Computed in the frame c above, where it is simply ā ← ā + α (R(c) a − ā).)
//   * Each direction's variance (tilt σ_a²/|ā|², heading) is clipped at 1 rad², "no information":
//     more only spreads P + R over more decades than float holds (a magnet at 1 cm inflates Σ_f by
//     10⁴–10⁵). The seed clipped Σ_f itself, which with the paper's raw field (in µT²) capped the
//     disturbance weighting far too low: levelFieldWithPrediction = false, BROAD 9D 3.65° → 1.95°.
//
// Without a magnetometer (6D), f is the predicted north direction in the body frame: the
// correction levels the attitude and leaves the heading to the gyroscope, whose uncertainty grows.
//
// Rules kept on every step: no input that is not finite, not positive or out of range enters the
// state (the step is skipped and a flag says why, estimator_flags.hpp); |q| = 1; P symmetric
// positive definite. No heap, no exceptions; Scalar = float on devices, double for reference.
#pragma once

#include <cstdint>

#include "core/aqua.hpp"
#include "core/estimator_flags.hpp"
#include "core/magnetic_disturbance.hpp"
#include "core/quaternion.hpp"
#include "core/rest_bias_estimator.hpp"
#include "core/sample_checks.hpp"

namespace strapdown {

// Settings, plain data so the firmware can store them and the host can set them one by one.
struct AquaKalmanFilterParameters {
    float gyroscopeNoise = 0.007f;            // σ_ω, rad/s: white noise (and unmodelled drift) of one sample
    float accelerometerNoise = 0.1f;          // σ_a, m/s²: of the low-passed specific force ā (noise, small motion)
    float magnetometerNoise = 1.0f;           // σ_m, µT: noise (and local field error) of one sample
    float accelerationDeviationScale = 10.0f; // δ_a, m/s²: Σ_a grows by (1 + (Δ/δ_a)²); 0 = off
    float accelerometerTimeConstant = 1.0f;   // τ_a, s: low-pass of the specific force and of Δ² (above); 0 = off
    float gravity = 9.80665f;                 // g, m/s²: the norm a still accelerometer reads
    float headingNoise6D = 0.05f;             // σ of the 6D pseudo field (unit vector, ≈ rad)
    float initialCovariance = 0.01f;          // P₀ = this · I at initialisation (quaternion units²)
    float maximumAngularRate = 40.0f;         // rad/s: faster ω is rejected (2000 °/s is 34.9 rad/s)
    float minimumAcceleration = 0.5f;         // m/s²: a shorter a (free fall) gives no correction
    float maximumAcceleration = 320.0f;       // m/s²: beyond ±32 g the sample is rejected
    float minimumMagneticField = 1.0f;        // µT: a shorter m gives a 6D correction
    float maximumMagneticField = 5000.0f;     // µT: beyond the largest MEMS range, rejected
    float maximumTimeStep = 1.0f;             // s: a longer Δt is rejected (the link stalled)
    bool levelFieldWithPrediction = true;     // heading from the field levelled by x⁻ (see above)
    float magneticNormDeviationScale = 2.0f;  // δ_|m|, µT: Σ_f grows with (Δ|m|/δ)² (above); 0 = off
    float magneticDipDeviationScale = 0.3f;   // δ_dip, rad: Σ_f grows with (Δdip/δ)² (above); 0 = off (see magnetic_disturbance.hpp)
    float magneticReferenceTimeConstant = 30.0f;  // s: how fast the field reference follows
    bool restBiasEstimation = true;           // remove the gyroscope bias measured at rest (eq. 3)
    float restGyroscopeThreshold = 0.035f;    // rad/s, see rest_bias_estimator.hpp
    float restAccelerometerThreshold = 0.5f;  // m/s²
    float restMinimumTime = 1.5f;             // s
    float maximumGyroscopeBias = 0.035f;      // rad/s: the rest bias is clipped to this
};

template <typename Scalar> class AquaKalmanFilterT {
public:
    using Vector3 = Vector3T<Scalar>;
    using Vector4 = Vector4T<Scalar>;
    using Matrix4 = Matrix4T<Scalar>;

    explicit AquaKalmanFilterT(const AquaKalmanFilterParameters& parameters = AquaKalmanFilterParameters());

    // Takes effect from the next step; the state is kept.
    void setParameters(const AquaKalmanFilterParameters& parameters);
    const AquaKalmanFilterParameters& parameters() const { return parameters_; }

    // 9D step: ω [rad/s], a [m/s²], m [µT], Δt [s]. Returns the step's flags.
    uint16_t update(const Vector3& gyr, const Vector3& acc, const Vector3& mag, Scalar dt);
    // 6D step (no magnetometer).
    uint16_t update(const Vector3& gyr, const Vector3& acc, Scalar dt);

    // Forget the attitude; the next valid accelerometer (and magnetometer) sample re-initialises it.
    void reset();
    // Sets the attitude (normalised); keeps P. Refused (returns false) when q is not finite or zero.
    bool setQuaternion(const Vector4& q);

    bool initialized() const { return state_.initialized; }
    const Vector4& quaternion() const { return state_.q; }
    Vector3 eulerAngles() const { return quat::toEulerZYX<Scalar>(state_.q); }  // (roll, pitch, yaw), rad
    Matrix4 covariance() const;  // of x, in its (w, x, y, z) coordinates
    const Vector3& gyroscopeBias() const { return rest_.bias(); }  // rad/s, from rest (eq. 3)
    bool atRest() const { return rest_.atRest(); }
    uint16_t flags() const { return state_.flags; }

private:
    // Derived from the parameters once, not on every step.
    struct Coefficients {
        Scalar gyroscopeVariance;
        Scalar quarterAccelerometerVariance;  // ¼ σ_a² (¼: the measurement noise of δz = ½ E ⊗ z)
        Scalar quarterMagnetometerVariance;   // ¼ σ_m²
        Scalar inverseDeviationScaleSquared;  // 1/δ_a², 0 when off
        Scalar inverseAccelerometerTimeConstant;  // 1/τ_a, 1/s: α from Δt by a product (low_pass.hpp); 0 = off
        Scalar quarterHeadingVariance6D;      // ¼ σ² of the 6D pseudo field
    };
    struct State {
        Vector4 q;          // x, the attitude
        Vector4 frame;      // c: the rotation the gyroscope has integrated since reset (header comment)
        Vector4 qInFrame;   // x̃ = x ⊗ c*
        Matrix4 P;          // P̃ = [c]_Rᵀ P [c]_R: the covariance in the frame c, its upper triangle kept
        Vector3 accLowPass;         // specific force low-passed in a non-rotating frame, body axes, m/s²
        Scalar deviationLowPass;    // Δ² low-passed, (m/s²)²
        Scalar accAlphaDt;          // the Δt accAlpha was computed for
        Scalar accAlpha;            // 1 − exp(−Δt/τ_a)
        Scalar processNoiseDt;      // the Δt processNoise was computed for
        Scalar processNoise;        // (Δt/2)² σ_ω²
        Scalar processNoiseDiagonal;  // processNoise + the floor (aqua_kalman_filter.cpp)
        uint8_t frameSteps;         // predictions since reset, modulo 256: c is renormalised every 16th
        bool accLowPassValid;
        bool initialized;
        uint16_t flags;
    };

    uint16_t step(const Vector3& gyr, const Vector3& acc, const Vector3* mag, Scalar dt);
    void predict(const Vector3& gyr, Scalar dt);
    uint16_t correct(const Vector3& acc, const Vector3* mag, Scalar acc2, Scalar mag2, Scalar dt);
    Scalar lowPassAccelerometer(const Vector3& acc, Scalar acc2, Scalar dt);
    bool initialise(const Vector3& acc, const Vector3* mag);
    void setAttitude(const Vector4& q);  // x = q (unit), x̃ to match; P kept

    AquaKalmanFilterParameters parameters_;
    SampleLimitsT<Scalar> limits_;  // the screening's limits, squared once (sample_checks.hpp)
    Coefficients coefficients_;
    State state_;
    RestBiasEstimatorT<Scalar> rest_;
    MagneticDisturbanceT<Scalar> magneticDisturbance_;
};

using AquaKalmanFilter = AquaKalmanFilterT<float>;

extern template class AquaKalmanFilterT<float>;
extern template class AquaKalmanFilterT<double>;

}  // namespace strapdown
