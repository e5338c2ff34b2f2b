#include "core/multiplicative_kalman_filter.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>

#include "core_read_only.hpp"

#include "core/aqua.hpp"
#include "core/low_pass.hpp"
#include "core/estimator_common.hpp"

namespace strapdown {
namespace {

template <typename S> constexpr S pi() { return S(3.14159265358979323846); }

// κ, the gyroscope's residual scale-factor error (relative): a rotation by θ is integrated with an
// error of about κ |θ|, so a fast rotation makes the attitude less certain than a slow one. It
// enters the inclination's process noise only (σ_ω² Δt² + κ² |θ|² on δθ_x, δθ_y): the
// accelerometer, which no magnet disturbs, then corrects the inclination sooner after a fast
// turn, while heading keeps the gyroscope's trust, so a disturbed field cannot turn it sooner
// (with the same term on heading too, BROAD's attached-magnet trials lost more than fast rotation
// gained). 0.15 %: calibrated MEMS gyroscopes keep a few 0.1 % (the MPU-9250's datasheet gives
// ±3 % before calibration); BROAD dev CV is flat over 0.1–0.5 % in 9D (1.99–2.01°) and best at
// ≤ 0.2 % in 6D.
constexpr float kGyroscopeScaleFactorError = 0.0015f;

// Element by element rather than Eigen's small expressions: at -Os those are not all inlined, and
// each call costs more than a float operation's worth of moves on a core without an FPU; one
// shared function (or a loop) rather than unrolled copies keeps the AVR's flash small (dot3:
// quaternion.hpp).
// a × b, as a loop over the cyclic (i, j, k); the vectors read in place (a quaternion's vector part,
// δx's δθ) rather than copied into Vector3 temporaries.
template <typename S> Vector3T<S> cross(const S* a, const S* b) {
    Vector3T<S> r;
    for (uint8_t i = 0; i < 3; ++i) {
        const int j = i == 2 ? 0 : i + 1, k = j == 2 ? 0 : j + 1;
        r(i) = a[j] * b[k] - a[k] * b[j];
    }
    return r;
}

// k_i = (W c)_i / s = w_i × inverse and δx_i += k_i ν (δx_i = k_i ν on the step's first
// correction), for the rows i in `rows` (bit i); w_i read from k[6 i] (P's row `index`) and k_i
// written there in its place, but for i = index (that place is c_index's, kept). Out of line, as
// subtractScaledRows: its pointers and the two factors stay in registers across the soft-float
// calls (in scalarUpdate the AVR kept its pointers in the frame: ~110 cycles of loop a row).
// The same operations as before: the same bits.
template <typename S>
[[gnu::noinline]] void formGain(S* k, S* dx, S inverse, S nu, uint8_t rows, uint8_t index, bool first) {
    for (uint8_t i = 0, bit = 1; i < 6; ++i, bit = uint8_t(bit << 1), k += 6, ++dx) {
        if (!(rows & bit)) continue;
        const S ki = *k * inverse;
        if (i != index) *k = ki;
        const S step = ki * nu;
        *dx = first ? step : *dx + step;
    }
}

// P(i, j) −= a_i x_j for the rows i ≥ firstRow in `rows` and the columns j ≥ i in `columns` (bit
// i, bit j), and P(j, i) alike: rows of the Joseph form's upper triangle, mirrored (scalarUpdate);
// a_i (from row firstRow on) and x_j `aStride` and `xStride` elements apart. The pointers walk P's
// row i (6 apart, column-major), its mirror (column i, contiguous), a and x, each advanced by its
// step rather than indexed: few enough values to stay in registers across the soft-float calls
// (the AVR: ~60 cycles of loop per element instead of ~175 as one loop over all (i, j) testing
// masks). The same products and differences in the same order as element by element: the same bits.
template <typename S>
[[gnu::noinline]] void subtractScaledRows(S* P, uint8_t firstRow, uint8_t rows, const S* a, uint8_t aStride, const S* x,
                                          uint8_t xStride, uint8_t columns) {
    S* diagonal = P + 7 * firstRow;  // P(i, i)
    x += xStride * firstRow;
    for (uint8_t rowBit = uint8_t(1u << firstRow); rowBit < 0x40;
         rowBit = uint8_t(rowBit << 1), diagonal += 7, a += aStride, x += xStride) {
        if (!(rows & rowBit)) continue;
        const S ai = *a;
        S* upper = diagonal;
        S* lower = diagonal;
        const S* xj = x;
        for (uint8_t bit = rowBit; bit < 0x40; bit = uint8_t(bit << 1), upper += 6, ++lower, xj += xStride) {
            if (!(columns & bit)) continue;
            const S p = *upper - ai * *xj;
            *upper = p;
            *lower = p;
        }
    }
}

// Row `i` of R times v (R column-major: the row's elements are 3 apart).
template <typename S> S rowTimes(const Matrix3T<S>& R, int i, const Vector3T<S>& v) { return dot3(&R(i, 0), v.data(), 3); }

// AQUA's attitude from one sample (aqua.hpp, aquaAttitude: Valenti, Dryanovski & Xiao 2015,
// q = q_mag ⊗ q_acc, eq. 25, 26, 35, 36), composed of the filter's own rotation-matrix and
// quaternion code rather than AQUA's scaled solution (aquaSolve): the same factors and branches,
// the levelled field l = R(q_acc) m taken with the unit q_acc, so the same quaternion to rounding
// (tests/core/test_multiplicative_kalman_filter.cpp holds it to aqua9D's and aqua6D's), and an
// MEKF-only build links none of AQUA (the ATmega328P: 1.9 KB of flash). In 6D (no field, or one
// within ~0.6° of vertical) the same operations as AQUA: the same bits.
// For a_z < 0, eq. 25's other branch is the first one of the sample turned by 180° about x,
// a' = (a_x, −a_y, −a_z) (and m alike), times e_x afterwards (aqua.cpp): exact sign flips.
template <typename S> bool aquaInitialAttitude(const Vector3T<S>& acc, const Vector3T<S>* mag, Vector4T<S>& q) {
    const S acc2 = squaredNorm3(acc);
    if (!positiveValue(acc2) || !isFiniteValue(acc2)) return false;  // no direction (the samples are screened finite)
    const bool upperBranch = notNegativeValue(acc(2));  // a_z ≥ 0
    const S ay = upperBranch ? acc(1) : -acc(1), az = upperBranch ? acc(2) : -acc(2);
    q = Vector4T<S>(std::sqrt(acc2) + az, ay, -acc(0), S(0));  // q_acc'(a') = |a| s q_acc (eq. 25)
    if (mag != nullptr) {
        const Vector3T<S> m((*mag)(0), upperBranch ? (*mag)(1) : -(*mag)(1), upperBranch ? (*mag)(2) : -(*mag)(2));
        const Matrix3T<S> R = quat::toRotationMatrix<S>(quat::normalised<S>(q));
        const S lx = rowTimes(R, 0, m), ly = rowTimes(R, 1, m);  // the levelled field's horizontal part (eq. 26)
        const S horizontal2 = lx * lx + ly * ly;
        const S ratio = aquaMinimumHorizontalFieldRatio<S>();
        if (horizontal2 > ratio * ratio * squaredNorm3(m)) {  // else no heading: q_acc alone (6D)
            // Eq. 35 times its denominator: (G + l_y, 0, 0, l_x) for l_y ≥ 0, else (l_x, 0, 0, G − l_y).
            const S horizontal = std::sqrt(horizontal2);
            const bool north = notNegativeValue(ly);
            const Vector4T<S> heading(north ? horizontal + ly : lx, S(0), S(0), north ? lx : horizontal - ly);
            q = quat::multiply<S>(heading, q);  // eq. 36, q_mag' ⊗ q_acc'
        }
    }
    if (!upperBranch) q = Vector4T<S>(-q(1), q(0), q(3), -q(2));  // ⊗ e_x
    q = quat::normalised<S>(q);
    return true;
}

// The parameters' defaults, each beside its member's name, in the members' order (what each means:
// the header). One constant image, SD_CORE_READ_ONLY (in flash on the AVR, ../read_only/), which
// the constructor copies over the struct in one call.
#define STRAPDOWN_MEKF_DEFAULTS(DEFAULT)                                         \
    DEFAULT(gyroscopeNoise, 0.007f)                         /* rad/s */           \
    DEFAULT(biasRandomWalk, 1e-6f)                          /* rad/s/√s */        \
    DEFAULT(initialBiasSigma, 0.01f)                        /* rad/s (0.6 °/s) */ \
    DEFAULT(initialTiltSigma, 0.05f)                        /* rad */             \
    DEFAULT(initialHeadingSigma, 0.2f)                      /* rad */             \
    DEFAULT(accelerometerNoise, 0.1f)                       /* m/s² */            \
    DEFAULT(accelerometerTimeConstant, 3.0f)                /* s */               \
    DEFAULT(accelerationDeviationScale, 10.0f)              /* m/s² */            \
    DEFAULT(motionBiasAccelerationThreshold, 0.5f)          /* m/s² */            \
    DEFAULT(magnetometerNoise, 1.5f)                        /* µT */              \
    DEFAULT(magneticNormDeviationScale, 2.0f)               /* µT */              \
    DEFAULT(magneticDipDeviationScale, 0.3f)                /* rad */             \
    DEFAULT(magneticReferenceTimeConstant, 30.0f)           /* s */               \
    DEFAULT(restGyroscopeNoise, 0.003f)                     /* rad/s */           \
    DEFAULT(restGyroscopeThreshold, 0.035f)                 /* rad/s */           \
    DEFAULT(restAccelerometerThreshold, 0.5f)               /* m/s² */            \
    DEFAULT(restMinimumTime, 1.5f)                          /* s */               \
    DEFAULT(maximumGyroscopeBias, 0.1f)                     /* rad/s */           \
    DEFAULT(gravity, 9.80665f)                              /* m/s² */            \
    DEFAULT(maximumAngularRate, 40.0f)                      /* rad/s */           \
    DEFAULT(minimumAcceleration, 0.5f)                      /* m/s² */            \
    DEFAULT(maximumAcceleration, 320.0f)                    /* m/s² */            \
    DEFAULT(minimumMagneticField, 1.0f)                     /* µT */              \
    DEFAULT(maximumMagneticField, 5000.0f)                  /* µT */              \
    DEFAULT(maximumTimeStep, 1.0f)                          /* s */               \
    /* end */

#define STRAPDOWN_MEKF_DEFAULT_VALUE(member, value) value,
constexpr float kDefaults[] SD_CORE_READ_ONLY = {STRAPDOWN_MEKF_DEFAULTS(STRAPDOWN_MEKF_DEFAULT_VALUE)};
#undef STRAPDOWN_MEKF_DEFAULT_VALUE

// The image is the struct's layout: as many floats as the struct has bytes, each default at its
// member's offset (a member moved or added in the header without its default here does not compile).
#define STRAPDOWN_MEKF_DEFAULT_OFFSET(member, value) offsetof(MultiplicativeKalmanFilterParameters, member),
constexpr size_t kDefaultOffsets[] = {STRAPDOWN_MEKF_DEFAULTS(STRAPDOWN_MEKF_DEFAULT_OFFSET)};
#undef STRAPDOWN_MEKF_DEFAULT_OFFSET
#undef STRAPDOWN_MEKF_DEFAULTS
constexpr bool defaultsInMembersOrder() {
    for (size_t i = 0; i < sizeof kDefaultOffsets / sizeof kDefaultOffsets[0]; ++i)
        if (kDefaultOffsets[i] != i * sizeof(float)) return false;
    return true;
}
static_assert(sizeof kDefaults == sizeof(MultiplicativeKalmanFilterParameters) && defaultsInMembersOrder(),
              "kDefaults must hold one default per member, in the members' order");

}  // namespace

MultiplicativeKalmanFilterParameters::MultiplicativeKalmanFilterParameters() {
    coreReadOnlyCopy(this, kDefaults, sizeof kDefaults);
}

template <typename S>
MultiplicativeKalmanFilterT<S>::MultiplicativeKalmanFilterT(const MultiplicativeKalmanFilterParameters& parameters) {
    setParameters(parameters);
    reset();
}

template <typename S> void MultiplicativeKalmanFilterT<S>::setParameters(const MultiplicativeKalmanFilterParameters& p) {
    using Parameters = MultiplicativeKalmanFilterParameters;
    limits_.set(p);
    // The coefficients that are one parameter each, its square (a variance, from its σ) or the
    // value as it is: one loop over a constant table of (coefficient, parameter) places rather than
    // a call or a copy written out for each (AVR: 474 -> 378 B of code and a 24 B table).
    // The same operations, S(x) × S(x) or S(x): the same bits.
    constexpr uint8_t kSquared = 0x80;  // on the parameter's index: the coefficient is its square
#define STRAPDOWN_MEKF_COEFFICIENT(coefficient, parameter, squared)            \
    {uint8_t(offsetof(Coefficients, coefficient) / sizeof(S)),                 \
     uint8_t(offsetof(Parameters, parameter) / sizeof(float) | (squared ? kSquared : 0))}
    static constexpr uint8_t kFromParameter[][2] SD_CORE_READ_ONLY = {
        STRAPDOWN_MEKF_COEFFICIENT(gyroscopeVariance, gyroscopeNoise, true),
        STRAPDOWN_MEKF_COEFFICIENT(biasVariancePerSecond, biasRandomWalk, true),
        STRAPDOWN_MEKF_COEFFICIENT(accelerometerVariance, accelerometerNoise, true),
        STRAPDOWN_MEKF_COEFFICIENT(magnetometerVariance, magnetometerNoise, true),
        STRAPDOWN_MEKF_COEFFICIENT(restVariance, restGyroscopeNoise, true),
        STRAPDOWN_MEKF_COEFFICIENT(initialTiltSigma, initialTiltSigma, false),
        STRAPDOWN_MEKF_COEFFICIENT(initialHeadingSigma, initialHeadingSigma, false),
        STRAPDOWN_MEKF_COEFFICIENT(initialBiasSigma, initialBiasSigma, false),
        STRAPDOWN_MEKF_COEFFICIENT(gravity, gravity, false),
        STRAPDOWN_MEKF_COEFFICIENT(motionBiasAccelerationThreshold, motionBiasAccelerationThreshold, false),
        STRAPDOWN_MEKF_COEFFICIENT(maximumGyroscopeBias, maximumGyroscopeBias, false),
    };
#undef STRAPDOWN_MEKF_COEFFICIENT
    // Read and written through memcpy at the places the table names (both structs are plain
    // floats, or Scalars: offsetof / the element's size is an index).
    const unsigned char* const parameters = reinterpret_cast<const unsigned char*>(&p);
    unsigned char* const coefficients = reinterpret_cast<unsigned char*>(&coefficients_);
    for (const auto& place : kFromParameter) {
        uint8_t from[2];
        coreReadOnlyCopy(from, place, sizeof from);
        float x;
        std::memcpy(&x, parameters + (from[1] & ~kSquared & 0xff) * sizeof(float), sizeof x);
        const S value = (from[1] & kSquared) ? S(x) * S(x) : S(x);
        std::memcpy(coefficients + from[0] * sizeof(S), &value, sizeof value);
    }
    coefficients_.inverseDeviationScaleSquared = inverseDeviationScaleSquared<Parameters, S>(p);
    // 1/τ_a, so that the low-pass's coefficient takes Δt × (1/τ_a), no division per Δt (a board's
    // Δt differs by microseconds at every step); −1 for τ_a ≤ 0 (or NaN): the low-pass off.
    const float tau = p.accelerometerTimeConstant;
    coefficients_.inverseAccelerometerTimeConstant = tau > 0.0f ? S(1) / S(tau) : S(-1);
    state_.accAlphaDt = S(-1);
    state_.noiseDt = S(-1);

    // The detectors' settings as restDetectionParameters() and magneticDisturbanceParameters()
    // (estimator_common.hpp) give them, passed field by field.
    rest_.set(p.restGyroscopeThreshold, p.restAccelerometerThreshold, p.restMinimumTime,
              RestDetectionParameters{}.filterTimeConstant, p.gravity);
    magneticDisturbance_.set(p.magneticNormDeviationScale, p.magneticDipDeviationScale, p.magneticReferenceTimeConstant);
}

template <typename S> void MultiplicativeKalmanFilterT<S>::reset() {
    // The whole state zeroed at once (a float's +0 is all bits zero; false and 0 alike), then what
    // is not zero: q = identity and the Δt's the coefficients were formed for, "none" (AVR: one
    // loop instead of a store or a setZero() call per member). The prediction's and the low-pass's
    // coefficients become zero too; they are formed anew before being read, as noiseDt and
    // accAlphaDt say (−1: no Δt).
    std::memset(static_cast<void*>(&state_), 0, sizeof state_);
    state_.q(0) = S(1);
    state_.noiseDt = S(-1);
    state_.accAlphaDt = S(-1);
    rest_.reset();
    magneticDisturbance_.reset();
}

template <typename S> bool MultiplicativeKalmanFilterT<S>::setQuaternion(const Vector4& q) {
    const S norm = q.norm();
    if (!std::isfinite(norm) || !(norm > S(0))) return false;
    const Vector4 unit = q / norm;
    if (!state_.initialized) initialise(Vector3(S(0), S(0), S(1)), nullptr);  // sets P and b; q is set below
    state_.q = unit;
    return true;
}

template <typename S>
uint16_t MultiplicativeKalmanFilterT<S>::update(const Vector3& gyr, const Vector3& acc, const Vector3& mag, S dt) {
    return step(gyr, acc, &mag, dt);
}

template <typename S> uint16_t MultiplicativeKalmanFilterT<S>::update(const Vector3& gyr, const Vector3& acc, S dt) {
    return step(gyr, acc, nullptr, dt);
}

template <typename S> bool MultiplicativeKalmanFilterT<S>::initialise(const Vector3& acc, const Vector3* mag) {
    Vector4 q;
    if (!aquaInitialAttitude<S>(acc, mag, q)) return false;
    // Only ever called uninitialised, that is on the state as reset() left it (nothing else clears
    // `initialized`, and an uninitialised step returns before touching the state): b, δx and P are
    // zero already, `corrected` false; P's diagonal is all there is to set.
    state_.q = q;
    const S tilt = coefficients_.initialTiltSigma, heading = coefficients_.initialHeadingSigma;
    const S bias = coefficients_.initialBiasSigma;
    for (int i = 0; i < 6; ++i) {
        const S sigma = i < 2 ? tilt : (i == 2 ? heading : bias);
        state_.P(i, i) = sigma * sigma;
    }
    state_.initialized = true;
    return true;
}

template <typename S>
uint16_t MultiplicativeKalmanFilterT<S>::step(const Vector3& gyr, const Vector3& acc, const Vector3* mag, S dt) {
    uint16_t flags = 0;
    bool accOk = false;
    S acc2 = S(0), mag2 = S(0);  // |a|², |m|², computed once by the screening
    const Vector3* usableMag = screenFieldSamples(limits_, acc, mag, accOk, flags, acc2, mag2);
    if (!state_.initialized) {
        if (accOk && initialise(acc, usableMag)) flags |= kFlagInitialized | kFlagInitializedNow;
        state_.flags = flags;
        return flags;
    }

    const bool motionOk = screenMotionSamples(limits_, gyr, dt, flags);
    const bool dtOk = (flags & kFlagTimeStepRejected) == 0;  // screenMotionSamples' timeStepValid
    const S theta2 = motionOk ? predictAttitude(gyr, dt) : S(0);
    // R(q⁻), formed once: the prediction's Φ and both corrections use it.
    const Matrix3T<S> R = quat::toRotationMatrix<S>(state_.q);
    if (motionOk) predictCovariance(R, dt, theta2);

    if (accOk) {
        const bool atRest = motionOk && rest_.update(gyr, acc, dt);  // of the samples alone, not of the state
        // At rest the bias is corrected too (correctBiasAtRest); the tilt then takes one axis a
        // step, x and y in turn, each with half its variance: a step at rest makes as many scalar
        // updates as one in motion (AVR: ~9,000 cycles each), and still, the low-passed specific
        // force the tilt is measured on is the same on consecutive steps (BROAD: the same figures).
        const uint8_t tiltAxes = atRest ? ((state_.restSteps & 1) ? kTiltAxisY : kTiltAxisX) : kBothTiltAxes;
        // Both corrections linearise at x⁻ (their effects gather in δx until the injection).
        flags |= correctTilt(R, acc, acc2, dtOk ? dt : S(0), usableMag == nullptr, tiltAxes);
        if (usableMag != nullptr) flags |= correctHeading(R, *usableMag, mag2, dtOk ? dt : S(0));
        if (atRest) {
            flags |= kFlagAtRest;
            correctBiasAtRest(gyr);  // advances restSteps
        } else if (state_.restSteps != 0) {
            endRest();
        }
    }
    inject();

    if (!stateFinite()) {
        // Cannot happen with finite inputs; if it ever does, start again rather than stream NaN.
        flags |= kFlagNumericalReset;
        reset();
        if (accOk) initialise(acc, usableMag);
    }
    if (state_.initialized) flags |= kFlagInitialized;
    state_.flags = flags;
    return flags;
}

// Out of line (one call a step): the rotation vector and the quaternions it makes are then in its
// own frame, not in step()'s beside R, which keeps step()'s frame within the AVR's 63-byte
// displacements (two more instructions per access beyond them).
template <typename S> [[gnu::noinline]] S MultiplicativeKalmanFilterT<S>::predictAttitude(const Vector3& gyr, S dt) {
    // q ← q ⊗ exp((ω − b) Δt / 2), normalised once, at the end of the step (inject).
    Vector3 theta;  // the step's rotation vector, body frame
    for (uint8_t i = 0; i < 3; ++i) theta(i) = (gyr(i) - state_.b(i)) * dt;
    const S theta2 = dot3(theta.data(), theta.data());
    state_.q = quat::multiply<S>(state_.q, quat::fromRotationVectorUnnormalised<S>(theta, theta2));
    return theta2;
}

// The low-passed specific force was expressed with the old estimate: turned alike by the correction
// exp(δθ/2) (inject). Out of line, so that its vectors are in its own frame, not in inject()'s (the
// AVR's 63-byte displacements).
template <typename S>
[[gnu::noinline]] void MultiplicativeKalmanFilterT<S>::turnLowPass(const Vector4& correction, bool firstOrder) {
    // For |δθ_i| < 2^-15 rad (nearly every step) to first order, f += δθ × f: the second-order term
    // is below |δθ|²/2 < 1.4e-9 of |f|, under a float's rounding.
    // Otherwise exactly, as quat::rotateByUnit: t = 2 u × f, f + w t + u × t (u = vector part).
    Vector3& f = state_.accLowPass;
    if (firstOrder) {
        const Vector3 t = cross(state_.dx.data(), f.data());
        for (uint8_t i = 0; i < 3; ++i) f(i) += t(i);
    } else {
        const S* u = correction.data() + 1;
        Vector3 t = cross(u, f.data());
        for (uint8_t i = 0; i < 3; ++i) t(i) = twice(t(i));
        const Vector3 ut = cross(u, t.data());
        for (uint8_t i = 0; i < 3; ++i) f(i) = f(i) + correction(0) * t(i) + ut(i);
    }
}

template <typename S> bool MultiplicativeKalmanFilterT<S>::stateFinite() const {
    // Bit tests (sample_checks.hpp); Eigen's allFinite() would subtract each coefficient from itself
    // (58 software-float subtractions and comparisons on a core without an FPU). The whole of P
    // (symmetric: its lower triangle holds the upper's bits, so the same answer) through the one
    // loop that screens the samples, rather than a walk of its upper triangle of its own (AVR: ~100
    // B of flash for 15 bit tests, ~200 cycles).
    return allFiniteValues(state_.q) && allFiniteValues(state_.b) && allFiniteValues(state_.P);
}

template <typename S> void MultiplicativeKalmanFilterT<S>::predictCovariance(const Matrix3T<S>& R, S dt, S theta2) {
    // P = [[A, B], [Bᵀ, C]], Φ = [[I, G], [0, I]] with G = −R(q) Δt:
    //   Φ P Φᵀ = [[A + G Bᵀ + B Gᵀ + G C Gᵀ, M], [Mᵀ, C]],  M = B + G C.
    // With H = G/2 and N = B + H C (so M = N + H C): G Bᵀ + B Gᵀ + G C Gᵀ = 2 (H Nᵀ + N Hᵀ), one
    // 3×3 product fewer than the textbook form. Plain loops over the upper triangle, mirrored:
    // fixed-size loops cost less than Eigen's unrolled block products, on the host as on a core
    // without an FPU.
    Matrix6& P = state_.P;
    if (!sameBits(dt, state_.noiseDt)) {  // formed once per Δt (a fixed sample rate: once); dt > 0 here
        state_.attitudeNoise = coefficients_.gyroscopeVariance * dt * dt;  // σ_ω² Δt²
        state_.minusHalfDt = -half(dt);
        state_.biasNoise = coefficients_.biasVariancePerSecond * dt;
        state_.noiseDt = dt;
    }
    const S attitudeNoise = state_.attitudeNoise;
    const S inclinationNoise = attitudeNoise + S(kGyroscopeScaleFactorError * kGyroscopeScaleFactorError) * theta2;
    const S minusHalfDt = state_.minusHalfDt;
    // N and H C kept in P itself rather than in arrays of their own: N_ij in the lower-left block at
    // P(3 + j, i) (so that N's row i is P's column i there, contiguous), (H C)_ij in the upper-right
    // block at P(i, 3 + j) (B_ij, in both blocks, is not read again once N_ij is formed; both
    // blocks become M = N + H C last): one 3×3 array (H) on the stack, not three, so that the AVR's
    // frame stays near its 63-byte displacements (two more instructions per access beyond them).
    // H in R's column-major order: one flat loop forms it, and its row i is read 3 apart. The same
    // operations in the same order as with the arrays: the same bits.
    S H[9];  // H(i, j) at H[i + 3 j]
    const S* r = R.data();
    for (uint8_t k = 0; k < 9; ++k) H[k] = minusHalfDt * r[k];
    for (uint8_t i = 0; i < 3; ++i)
        for (uint8_t j = 0; j < 3; ++j) {
            // (H C)_ij: C's column j is contiguous (column-major). Through dot3(), as the two products
            // below: one call site of its three products and two sums instead of three inline
            // copies (AVR: ~400 B of flash, for ~150 cycles a call).
            const S hc = dot3(&H[i], &P(3, 3 + j), 3);
            P(3 + j, i) += hc;  // N = B + H C
            P(i, 3 + j) = hc;
        }
    // (H Nᵀ)_ij = H_i · N_j, N's row j read from P's lower-left block (P(3, j), contiguous).
    for (uint8_t i = 0; i < 3; ++i)
        for (uint8_t j = i; j < 3; ++j) {
            const S xij = dot3(&H[i], &P(3, j), 3);  // (H Nᵀ)_ij
            const S xji = i == j ? xij : dot3(&H[j], &P(3, i), 3);
            S sum = xij + xji;
            const S a = P(i, j) + twice(sum);  // exact
            P(i, j) = a;
            P(j, i) = a;
        }
    for (uint8_t i = 0; i < 3; ++i)
        for (uint8_t j = 0; j < 3; ++j) {
            const S m = P(3 + j, i) + P(i, 3 + j);  // M = N + H C
            P(i, 3 + j) = m;
            P(3 + j, i) = m;
        }
    // Q on the diagonal, added last (the same sums as within the loops above: the same bits).
    const S biasNoise = state_.biasNoise;
    for (uint8_t i = 0; i < 6; ++i) P(i, i) += i < 2 ? inclinationNoise : (i == 2 ? attitudeNoise : biasNoise);
    // Without heading information the heading variance would grow for ever: cap it at π² by
    // scaling its row and column (D P D keeps P positive definite).
    const S cap = pi<S>() * pi<S>();
    if (!magnitudeBelow(P(2, 2), cap) && P(2, 2) > cap) {  // the bit test first: the comparison only near the cap
        const S scale = std::sqrt(cap / P(2, 2));
        for (uint8_t i = 0; i < 6; ++i) {
            P(2, i) *= scale;
            if (i != 2) P(i, 2) = P(2, i);
        }
        P(2, 2) *= scale;
    }
}

template <typename S>
bool MultiplicativeKalmanFilterT<S>::scalarUpdate(uint8_t index, S innovation, S variance, uint8_t options,
                                                  const Vector3* fixedBiasDirection) {
    const bool headingOnly = options & kHeadingOnly, keepBias = options & kKeepBias, outlierTest = options & kOutlierTest;
    // The measurement is δx[index] + noise; `innovation` is taken against the state before this
    // step's corrections, so the corrections already made in this step are subtracted first (none
    // before the first: δx is zero then, and x − 0 is x).
    Matrix6& P = state_.P;
    Vector6& dx = state_.dx;
    const bool first = !state_.corrected;
    const S nu = first ? innovation : innovation - dx(index);
    const S s = P(index, index) + variance;
    const bool outlier = outlierTest && beyondThreeSigma(nu, s);
    // s > 0 and finite, as bits (a soft-float comparison otherwise); s is P's diagonal plus r.
    if (!positiveValue(s) || !isFiniteValue(s)) return outlier;
    const S inverse = S(1) / s;  // one division; the gain is (W c) / s = (W c) × (1/s)
    // c = P h, h = e_index: P's column `index`, contiguous (column-major), read in place rather
    // than copied (the AVR's frame then stays within its 63-byte displacements): the Joseph form
    // below writes that row and column last.
    const S* c = &P(0, index);
    // The gain k = W c / s, W the rows a correction may change. A field sample may only turn
    // heading: zero inclination rows, and zero bias rows too, since a bias learned from a disturbed
    // field would tilt the attitude once the body turns (the bias is observable from the
    // accelerometer and at rest). An outlier's error is not white: it may nudge the attitude, never
    // the bias, which would keep it. Without heading information (fixedBiasDirection v, 6D) the
    // heading stays the gyroscope's and the bias gain loses its part along v: W = diag(1, 1, 0,
    // I − v vᵀ). Otherwise W is a 0/1 mask.
    const bool zeroBias = outlier || keepBias;
    const bool projected = fixedBiasDirection != nullptr && !zeroBias;
    // The rows in the gain (W's 0/1 diagonal, or its projected bias rows) and those where e may be
    // non-zero, as bit masks (bit i: row i) rather than bool arrays: the AVR's frame stays within
    // its 63-byte displacements (two more instructions per access beyond them). Bytes, as are the
    // row index and the loops' counters: an int is two registers on the AVR, every mask, shift and
    // comparison twice the code (AVR: 1,432 -> 1,254 B of scalarUpdate with its uint8_t index).
    const uint8_t inclinationRows = headingOnly ? 0 : 0x03, headingRow = fixedBiasDirection == nullptr ? 0x04 : 0;
    const uint8_t use = inclinationRows | headingRow | (zeroBias ? 0 : 0x38);
    // e = (I − W) c, the part of c the gain leaves out: c_i on a row W zeroes (read in place),
    // v_i (v · c) on the projected bias rows (projectedE), zero elsewhere.
    // The gain k, kept in P's row `index` (j ≠ index): that row is column `index` (c) mirrored, not
    // read by the Joseph form below (which skips it) and written last, so it holds k_j meanwhile
    // rather than a sixth-element array on the stack. k_index only enters δx; k_j of a row out of
    // the gain (zero) is never read below. The row holds c_j, W c's element on a row in the gain
    // of a 0/1 mask, before; on a projected bias row c_j − e_j is put there first: k_j = w_j / s
    // is then formed in place (formGain).
    S* const k = &P(index, 0);  // k_j at k[6 j] (column-major)
    S projectedE[3];
    if (projected) {
        const Vector3& v = *fixedBiasDirection;
        const S along = dot3(v.data(), c + 3);
        for (uint8_t i = 0; i < 3; ++i) {
            projectedE[i] = v(i) * along;
            k[6 * (3 + i)] = c[3 + i] - projectedE[i];
        }
    }
    formGain(k, dx.data(), inverse, nu, use, index, first);
    state_.corrected = true;
    // The Joseph form with this gain, valid for any W: (I − k hᵀ) P (I − k hᵀ)ᵀ + r k kᵀ
    // = P − k cᵀ − c kᵀ + s k kᵀ, and with W c = c − e and k = (c − e)/s this is P − k cᵀ − e kᵀ,
    // symmetric (tests/core/test_multiplicative_kalman_filter.cpp checks it against the matrix
    // form). Where W = I it is the optimal P − c cᵀ/s. Its row `index` is c_j (1 − c_index/s) =
    // c_j r/s (e_index = 0: that row is always in the gain): a product, not a subtraction, and
    // positive on the diagonal by construction. Only the upper triangle is formed, then mirrored.
    // Row by row (subtractScaledRows): a row in the gain loses k_i c_j on every column, a row with
    // e_i ≠ 0 loses e_i k_j on the columns in the gain (both for a projected bias row, in that
    // order), a row in neither (k_i = k_j = 0) keeps its elements. k_j = P(index, j), 6 apart;
    // e_i is c_i on the rows out of the gain, projectedE on the projected ones.
    const uint8_t others = uint8_t(~(1u << index)) & 0x3f;  // the rows and columns but `index`
    const uint8_t usedColumns = use & others;
    subtractScaledRows(P.data(), 0, usedColumns, k, 6, c, 1, others);
    if (~use & others) subtractScaledRows(P.data(), 0, uint8_t(~use & others), c, 1, k, 6, usedColumns);
    if (projected) subtractScaledRows(P.data(), 3, 0x38, projectedE, 1, k, 6, usedColumns);
    const S rowScale = variance * inverse;  // r/s
    for (uint8_t j = 0; j < 6; ++j) {  // row and column `index`, last: c is column `index`
        const S p = c[j] * rowScale;
        P(index, j) = p;
        P(j, index) = p;
    }
    return outlier;
}

template <typename S> uint16_t MultiplicativeKalmanFilterT<S>::correctTilt(const Matrix3T<S>& R, const Vector3& acc, S norm2, S dt,
                                                     bool withoutHeading, uint8_t axes) {
    const S deviation = std::sqrt(norm2) - coefficients_.gravity;  // |a| − g
    Vector3 accEarth;  // specific force, earth frame (x⁻)
    for (uint8_t i = 0; i < 3; ++i) accEarth(i) = rowTimes(R, i, acc);
    // Low-pass of the specific force in the (estimated) earth frame, time constant τ_a: linear
    // accelerations that come and go average out there while gravity stays (the idea of VQF's
    // inclination correction, Laidig & Seel 2023). τ_a = 0 uses each sample as it is.
    // dt ≥ 0 here (screened, or 0), the time constant a parameter: sign tests on the bits.
    const S inverseTau = coefficients_.inverseAccelerometerTimeConstant;
    if (!state_.accLowPassValid || !positiveValue(dt) || !notNegativeValue(inverseTau)) {
        state_.accLowPass = accEarth;
        state_.accLowPassValid = true;
    } else {
        if (!sameBits(dt, state_.accAlphaDt)) {  // dt > 0 here
            state_.accAlpha = lowPassCoefficient<S>(dt * inverseTau);  // at nearly every step on a board (low_pass.hpp)
            state_.accAlphaDt = dt;
        }
        const S alpha = state_.accAlpha;
        for (uint8_t i = 0; i < 3; ++i) state_.accLowPass(i) += alpha * (accEarth(i) - state_.accLowPass(i));
    }
    const Vector3& f = state_.accLowPass;
    const S inverseLength = S(1) / std::sqrt(dot3(f.data(), f.data()));  // up = f / |f|, measured up, earth frame
    // Innovation: up × e_z = (u_y, −u_x, 0), the rotation taking `up` onto e_z scaled to sin θ
    // rather than θ. Saturating like this (as AQUA-KF's chordal update does) measurably beats the
    // exact angle under sustained acceleration (BROAD fast translation: 2.8° vs 4.1° inclination),
    // and it is the same to first order.
    S variance = coefficients_.accelerometerVariance / norm2;  // σ_a² / |a|², rad²
    if (positiveValue(coefficients_.inverseDeviationScaleSquared)) {  // 1/δ_a² or 0, never NaN
        variance *= S(1) + deviation * deviation * coefficients_.inverseDeviationScaleSquared;
    }
    // Only a specific force close to g may teach the bias: under acceleration the tilt error is not
    // white, and a bias learned from it would stay long after the motion.
    const S biasThreshold = coefficients_.motionBiasAccelerationThreshold;
    // Bit tests first (magnitudeBelow needs a positive threshold; the parameter may be ≤ 0): the
    // soft-float comparison only when |deviation| is not below it.
    const bool keepBias = !(positiveValue(biasThreshold) && magnitudeBelow(deviation, biasThreshold)) &&
                          std::abs(deviation) > biasThreshold;
    // Without heading information the heading and the bias along the vertical are unobservable;
    // small correlations would still let tilt noise walk them. Keep both fixed.
    const Vector3 verticalInBody(R(2, 0), R(2, 1), R(2, 2));
    const Vector3* fixed = withoutHeading ? &verticalInBody : nullptr;
    // ν = (f_y, −f_x) / |f| on δθ_x, then δθ_y: one call site (−(f_x/|f|) is (−f_x)/|f| exactly).
    bool disturbed = false;
    // One axis of two (at rest, step() alternates them): with half the variance, the information of
    // both steps' corrections of that axis; f, a low-pass over τ_a = 3 s, is the same to within
    // its noise on two steps.
    if (axes != kBothTiltAxes) variance = half(variance);
    for (uint8_t axis = 0; axis < 2; ++axis) {
        if (!(axes & (1u << axis))) continue;
        const S component = axis == 0 ? f(1) : -f(0);
        disturbed |= scalarUpdate(axis, component * inverseLength, variance, (keepBias ? kKeepBias : 0) | kOutlierTest, fixed);
    }
    return disturbed ? uint16_t(kFlagAccelerometerDisturbed) : uint16_t(0);
}

template <typename S>
uint16_t MultiplicativeKalmanFilterT<S>::correctHeading(const Matrix3T<S>& R, const Vector3& mag, S mag2, S dt) {
    // The field in the earth frame, R m: its horizontal part (R m)_x, (R m)_y here, its vertical part
    // (R m)_z = m · up for the dip below.
    const S lx = rowTimes(R, 0, mag), ly = rowTimes(R, 1, mag);
    const S horizontal2 = lx * lx + ly * ly;
    const S minimum = aquaMinimumHorizontalFieldRatio<S>();
    // Both sides sums and products of squares of finite values, ≥ 0 and not NaN: ordered as their
    // bits read as integers (no soft-float comparison).
    const S least2 = minimum * minimum * mag2;
    if (!exceedsNonNegative(horizontal2, least2)) return kFlagMagnetometerDegenerate;
    bool disturbed = false;
    // The dip against the estimate's vertical: the tilt is well known here (initialised by AQUA,
    // corrected every sample), while the accelerometer's own vertical is off under acceleration.
    // R's last row is the estimate's up in the body frame, a unit vector: m · up is (R m)_z.
    // 1/|l_h|² serves both the dip's weight (1/cos² dip = |m|²/|l_h|², |l| = |m|: no division of
    // the weighting's own, magnetic_disturbance.hpp) and the variance. The test above keeps
    // |l_h|² > 1e-4 |m|²: 1/cos² dip < 1e4, within the weighting's floor.
    // 1/|l_h|² first, and 1/|l_h| as its square root: one division and one square root, as
    // 1/√|l_h|² takes, without the product that would square it again.
    const S inverseHorizontal2 = S(1) / horizontal2;
    const S inverseHorizontal = std::sqrt(inverseHorizontal2);  // 1/|l_h|
    const S factor =
        magneticDisturbance_.updateUnitUp(rowTimes(R, 2, mag), std::sqrt(mag2), mag2 * inverseHorizontal2, dt, disturbed);
    // The rotation about up turning (l_x, l_y) onto north (+y) is ψ = atan2(l_x, l_y); the
    // innovation is sin ψ = l_x / |l_h|, saturating like the tilt's (BROAD: 2.46° vs 2.63° mean).
    const S sinPsi = lx * inverseHorizontal;
    const S variance = coefficients_.magnetometerVariance * factor * inverseHorizontal2;
    const bool outlier = scalarUpdate(2, sinPsi, variance, kHeadingOnly | (disturbed ? kKeepBias : 0) | kOutlierTest, nullptr);
    return (disturbed || outlier) ? uint16_t(kFlagMagnetometerDisturbed) : uint16_t(0);
}

template <typename S> void MultiplicativeKalmanFilterT<S>::correctBiasAtRest(const Vector3& gyr) {
    // Still: the gyroscope reads its bias, ω = b + noise (H = [0 I], σ_rest); rest detection has
    // already vetted the samples, so a large ν here is a wrong bias to correct, not an outlier.
    // One axis a step, in turn (x, y, z), its measurement the mean of its n ≤ 3 readings since it
    // was last corrected, with variance σ_rest²/n: for a bias constant over three steps (its random
    // walk moves it by 1e-7 rad/s in 30 ms), the same information as every axis corrected with each
    // reading, for one scalar update a step instead of three (each ~10,000 cycles on the AVR: the
    // MEKF's update at rest was its longest by far). ν = mean − b: b already holds what the
    // readings taught the other axes; the readings themselves are independent of it.
    for (uint8_t i = 0; i < 3; ++i) state_.restSum(i) += gyr(i);
    const uint8_t steps = state_.restSteps;  // 0–5 in the rest's first six steps, then 6–11 over and over
    const uint8_t axis = steps % 3;
    const uint8_t readings = steps < 3 ? uint8_t(axis + 1) : uint8_t(3);  // axis a's first turn has a + 1
    // 1/n as constants chosen, not a table (on the AVR a float table indexed at run time sits in RAM)
    const S inverseCount = readings == 3 ? S(1) / S(3) : (readings == 2 ? S(0.5) : S(1));
    scalarUpdate(uint8_t(3 + axis), state_.restSum(axis) * inverseCount - state_.b(axis),
                 coefficients_.restVariance * inverseCount, 0, nullptr);
    state_.restSum(axis) = S(0);
    state_.restSteps = steps == 11 ? uint8_t(6) : uint8_t(steps + 1);  // a cycle of 6: the parity alternates on
}

template <typename S> void MultiplicativeKalmanFilterT<S>::endRest() {
    // The readings of a rest that ended are not a next rest's: each rest starts its own round.
    std::memset(state_.restSum.data(), 0, sizeof state_.restSum);
    state_.restSteps = 0;
}

template <typename S> void MultiplicativeKalmanFilterT<S>::inject() {
    const S* dtheta = state_.dx.data();  // δθ, read in place
    // Each |δθ_i| below `unitLimit` bounds |δθ|² by 3 unitLimit² ≤ 2ε, and below 2^-15 by 3·2^-30 <
    // 1e-8: bounds by comparisons, without |δθ|² (three products and two sums) on the common path.
    const S unitLimit = sizeof(S) == 4 ? S(1.0 / 4096) : S(1.0 / 134217728);  // 2^-12, 2^-27: 3 t² ≤ 2ε
    bool unitScalar = true, firstOrder = true;
    for (int i = 0; i < 3; ++i) {
        unitScalar = unitScalar && magnitudeBelow(dtheta[i], unitLimit);
        firstOrder = firstOrder && magnitudeBelow(dtheta[i], S(1.0 / 32768));
    }
    if (state_.corrected) {
        // exp(δθ/2) = (1 − |δθ|²/8 + …, (1/2 − |δθ|²/48 + …) δθ) rounds to exactly (1, δθ/2) when
        // unitScalar (|δθ|²/8 is at most a quarter of an ulp below 1, |δθ|²/48 less than half an
        // ulp below 1/2), nearly every step: quat::multiply then skips its products by 1.
        Vector4 correction;
        if (unitScalar) {
            correction(0) = S(1);
            for (int i = 0; i < 3; ++i) correction(1 + i) = half(dtheta[i]);
        } else {
            correction = quat::fromRotationVectorUnnormalised<S>(dtheta, dot3(dtheta, dtheta));
        }
        turnLowPass(correction, firstOrder);
        // The one normalisation of the step (prediction and correction both keep |q| = 1 to
        // rounding), of the product as it is formed: one copy of the quaternion, not two.
        state_.q = quat::normalisedNearUnit<S>(quat::multiply<S>(correction, state_.q));
    } else {
        state_.q = quat::normalisedNearUnit<S>(state_.q);
        return;  // δx is zero: b stays, and it is within its limit
    }
    const S limit = coefficients_.maximumGyroscopeBias;
    const bool positiveLimit = positiveValue(limit);  // magnitudeBelow needs it (the parameter is free)
    for (int i = 0; i < 3; ++i) {
        const S b = state_.b(i) + state_.dx(3 + i);
        // inside the limit (nearly always): a bit test instead of two soft-float comparisons
        const bool inside = positiveLimit && magnitudeBelow(b, limit);
        state_.b(i) = inside ? b : (b > limit ? limit : (b < -limit ? -limit : b));
    }
    std::memset(state_.dx.data(), 0, sizeof state_.dx);  // one call (AVR: Eigen's setZero() inlined here is 14 B more)
    state_.corrected = false;
}

template class MultiplicativeKalmanFilterT<float>;
template class MultiplicativeKalmanFilterT<double>;

}  // namespace strapdown
