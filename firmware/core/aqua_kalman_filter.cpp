#include "core/aqua_kalman_filter.hpp"

#include <cmath>

#include "core/estimator_common.hpp"
#include "core/low_pass.hpp"

namespace strapdown {
namespace {

// The quaternion's norm direction is not an attitude: R_k and Q_k have no component along q, so P
// would become singular there. Small floors on Q_k (isotropic) and on each scalar measurement's
// variance keep P positive definite (and well conditioned in float) without touching the tangent
// directions noticeably: 1e-7 in R is an attitude noise of 0.04°.
template <typename S> constexpr S processNoiseFloor() { return S(1e-14); }
template <typename S> constexpr S measurementNoiseFloor() { return S(1e-7); }
// The largest variance of a measured direction (rad²) that enters R_k: 1 rad² is no information.
template <typename S> constexpr S maximumDirectionVariance() { return S(1); }

// The filter keeps only the upper triangle of the symmetric P̃ (P(i, j), i ≤ j): every product
// below reads and writes those 10 coefficients, and the lower triangle is never current (it is
// mirrored where the whole matrix is handed out, covariance()).
template <typename S> inline S symmetricCoefficient(const Matrix4T<S>& P, int i, int j) {
    return i <= j ? P(i, j) : P(j, i);
}

template <typename S> bool upperTriangleFinite(const Matrix4T<S>& P) {
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i <= j; ++i)
            if (!isFiniteValue(P(i, j))) return false;
    return true;
}

// One scalar measurement y = hᵀx with noise variance r, taken by the linear Kalman filter (eqs.
// 7-9 for one row of C_k): y is 0 here (h ⟂ z_k, below). On P's upper triangle, written out (no
// loop, no index arithmetic: the float operations are the cost): u = Ph (16 multiplications),
// s = hᵀu + r, one reciprocal, k = u/s, and eq. 9 on the 10 coefficients kept.
// False when s is not positive (P has lost its meaning).
template <typename S> bool scalarUpdate(Matrix4T<S>& P, Vector4T<S>& x, const Vector4T<S>& h, S r) {
    // P's coefficients read where they are used rather than into ten named copies first (the
    // compiler keeps what it reuses): the same operations, ~100 AVR cycles a call fewer (benchvar.sh).
    const S h0 = h(0), h1 = h(1), h2 = h(2), h3 = h(3);
    const S u0 = P(0, 0) * h0 + P(0, 1) * h1 + P(0, 2) * h2 + P(0, 3) * h3;
    const S u1 = P(0, 1) * h0 + P(1, 1) * h1 + P(1, 2) * h2 + P(1, 3) * h3;
    const S u2 = P(0, 2) * h0 + P(1, 2) * h1 + P(2, 2) * h2 + P(2, 3) * h3;
    const S u3 = P(0, 3) * h0 + P(1, 3) * h1 + P(2, 3) * h2 + P(3, 3) * h3;
    const S s = h0 * u0 + h1 * u1 + h2 * u2 + h3 * u3 + r;
    if (!positiveValue(s) || !isFiniteValue(s)) return false;  // s > 0 on the bits (a NaN fails the finite test)
    const S inverse = S(1) / s;
    const S k0 = u0 * inverse, k1 = u1 * inverse, k2 = u2 * inverse, k3 = u3 * inverse;  // eq. 7
    const S innovation = h0 * x(0) + h1 * x(1) + h2 * x(2) + h3 * x(3);  // hᵀx; the measurement is 0
    P(0, 0) -= k0 * u0;  // eq. 9: P − k uᵀ = (I − k hᵀ) P, on the upper triangle
    P(0, 1) -= k0 * u1;
    P(1, 1) -= k1 * u1;
    P(0, 2) -= k0 * u2;
    P(1, 2) -= k1 * u2;
    P(2, 2) -= k2 * u2;
    P(0, 3) -= k0 * u3;
    P(1, 3) -= k1 * u3;
    P(2, 3) -= k2 * u3;
    P(3, 3) -= k3 * u3;
    x(0) -= k0 * innovation;  // eq. 8: x + k (0 − hᵀx)
    x(1) -= k1 * innovation;
    x(2) -= k2 * innovation;
    x(3) -= k3 * innovation;
    return true;
}

// [c]_R P [c]_Rᵀ: the covariance in the filter's quaternion coordinates from the one kept in the
// gyroscope's frame (header comment), from P̃'s upper triangle.
template <typename S> Matrix4T<S> fromGyroscopeFrame(const Matrix4T<S>& upper, const Vector4T<S>& frame) {
    Matrix4T<S> P;
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) P(i, j) = symmetricCoefficient(upper, i, j);
    const Matrix4T<S> c = quat::rightMatrix<S>(frame);
    Matrix4T<S> m = c * P * c.transpose();
    for (int j = 0; j < 4; ++j)
        for (int i = j + 1; i < 4; ++i) m(i, j) = m(j, i);  // symmetric to the last bit, as P̃ is
    return m;
}

}  // namespace

template <typename S>
AquaKalmanFilterT<S>::AquaKalmanFilterT(const AquaKalmanFilterParameters& parameters) {
    setParameters(parameters);
    reset();
}

template <typename S> void AquaKalmanFilterT<S>::setParameters(const AquaKalmanFilterParameters& p) {
    parameters_ = p;
    limits_.set(p);
    coefficients_.gyroscopeVariance = S(p.gyroscopeNoise) * S(p.gyroscopeNoise);
    // A quarter of each variance: δz = ½ E ⊗ z (correct()); scaling by ¼ is exact in binary float.
    coefficients_.quarterAccelerometerVariance = S(0.25) * (S(p.accelerometerNoise) * S(p.accelerometerNoise));
    coefficients_.quarterMagnetometerVariance = S(0.25) * (S(p.magnetometerNoise) * S(p.magnetometerNoise));
    coefficients_.inverseDeviationScaleSquared = inverseDeviationScaleSquared<AquaKalmanFilterParameters, S>(p);
    coefficients_.quarterHeadingVariance6D = S(0.25) * (S(p.headingNoise6D) * S(p.headingNoise6D));
    coefficients_.inverseAccelerometerTimeConstant =
        p.accelerometerTimeConstant > 0.0f ? S(1) / S(p.accelerometerTimeConstant) : S(0);
    state_.accAlphaDt = S(-1);
    state_.processNoiseDt = S(-1);
    magneticDisturbance_.setParameters(magneticDisturbanceParameters(p));
    rest_.setParameters(restDetectionParameters(p));
}

template <typename S> void AquaKalmanFilterT<S>::reset() {
    state_.q = quat::identity<S>();
    state_.frame = quat::identity<S>();
    state_.qInFrame = quat::identity<S>();
    state_.frameSteps = 0;
    state_.processNoiseDt = S(-1);
    state_.processNoise = S(0);
    state_.processNoiseDiagonal = processNoiseFloor<S>();
    state_.P = Matrix4::Identity() * S(parameters_.initialCovariance);
    state_.accLowPass.setZero();
    state_.deviationLowPass = S(0);
    state_.accAlphaDt = S(-1);
    state_.accAlpha = S(0);
    state_.accLowPassValid = false;
    state_.initialized = false;
    state_.flags = 0;
    magneticDisturbance_.reset();
    rest_.reset();
}

template <typename S> bool AquaKalmanFilterT<S>::setQuaternion(const Vector4& q) {
    const S norm = q.norm();
    if (!std::isfinite(norm) || !(norm > S(0))) return false;
    setAttitude(q / norm);
    state_.initialized = true;
    return true;
}

template <typename S> void AquaKalmanFilterT<S>::setAttitude(const Vector4& q) {
    state_.q = q;
    state_.qInFrame = quat::multiply<S>(q, quat::conjugate<S>(state_.frame));  // x̃ = x ⊗ c*
}

template <typename S> typename AquaKalmanFilterT<S>::Matrix4 AquaKalmanFilterT<S>::covariance() const {
    return fromGyroscopeFrame<S>(state_.P, state_.frame);
}

template <typename S>
uint16_t AquaKalmanFilterT<S>::update(const Vector3& gyr, const Vector3& acc, const Vector3& mag, S dt) {
    return step(gyr, acc, &mag, dt);
}

template <typename S> uint16_t AquaKalmanFilterT<S>::update(const Vector3& gyr, const Vector3& acc, S dt) {
    return step(gyr, acc, nullptr, dt);
}

template <typename S>
uint16_t AquaKalmanFilterT<S>::step(const Vector3& gyr, const Vector3& acc, const Vector3* mag, S dt) {
    uint16_t flags = 0;
    bool accOk = false;
    S acc2 = S(0), mag2 = S(0);  // |a|², |m|² of the samples, which the correction needs too
    const Vector3* usableMag = screenFieldSamples(limits_, acc, mag, accOk, flags, acc2, mag2);

    if (!state_.initialized) {
        if (accOk && initialise(acc, usableMag)) flags |= kFlagInitialized | kFlagInitializedNow;
        state_.flags = flags;
        return flags;
    }

    if (screenMotionSamples(limits_, gyr, dt, flags)) {
        if (parameters_.restBiasEstimation && accOk && rest_.update(gyr, acc, dt)) flags |= kFlagAtRest;
        if (parameters_.restBiasEstimation) {
            // ω − b component by component (Eigen's expression is an out-of-line loop on the AVR).
            const Vector3& bias = rest_.bias();
            predict(Vector3(gyr(0) - bias(0), gyr(1) - bias(1), gyr(2) - bias(2)), dt);
        } else {
            predict(gyr, dt);
        }
    }
    const bool dtOk = (flags & kFlagTimeStepRejected) == 0;  // screenMotionSamples' timeStepValid
    if (accOk) flags |= correct(acc, usableMag, acc2, mag2, dtOk ? dt : S(0));
    state_.q = quat::multiply<S>(state_.qInFrame, state_.frame);  // x = x̃ ⊗ c
    if (!allFiniteValues(state_.q) || !upperTriangleFinite(state_.P)) {
        // Cannot happen with finite inputs; if it ever does, start again rather than stream NaN.
        flags |= kFlagNumericalReset;
        reset();
        if (accOk) initialise(acc, usableMag);
    }
    if (state_.initialized) flags |= kFlagInitialized;
    state_.flags = flags;
    return flags;
}

template <typename S> void AquaKalmanFilterT<S>::predict(const Vector3& gyr, S dt) {
    // Eq. 5: x⁻ = x ⊗ exp(ω Δt / 2) = A x, A = [exp(ω Δt / 2)]_R. The filter keeps x and P in the
    // frame c that the gyroscope turns (header comment): c ← c ⊗ δq, and x̃ = x ⊗ c*, P̃ do not move.
    const Vector3 theta(gyr(0) * dt, gyr(1) * dt, gyr(2) * dt);
    const S angle2 = theta(0) * theta(0) + theta(1) * theta(1) + theta(2) * theta(2);
    const Vector4 increment = quat::fromRotationVectorUnnormalised<S>(theta, angle2);  // renormalised every 16th step (below)
    state_.frame = quat::multiply<S>(state_.frame, increment);
    // Back onto the unit sphere by one Newton step for 1/|c|, every 16th step: each product moves
    // |c|² from 1 by float rounding only (~1e-7), and the step removes the drift to second order.
    // (½ |c|² halved on its bits, half(), quaternion.hpp; |c|² summed by squaredNorm4: no Eigen reduction.)
    if ((++state_.frameSteps & 15u) == 0) {
        const S scale = S(1.5) - half(quat::squaredNorm4<S>(state_.frame));
        for (uint8_t i = 0; i < 4; ++i) state_.frame(i) *= scale;
    }
    // The low-passed specific force ā is kept in the frame c, where what is fixed in inertial space
    // stays put (header comment): nothing to do here.
    // Eq. 6 with Q_k = (Δt/2)² Ξ Σ_ω Ξᵀ, Ξ(q) v = q ⊗ (0, v); Σ_ω = σ_ω² I. Ξ's columns are
    // orthonormal and orthogonal to the unit q, so Ξ Ξᵀ = I − q qᵀ; in the frame c,
    // [c]_Rᵀ (I − x xᵀ) [c]_R = I − x̃ x̃ᵀ, added to P̃ term by term (upper triangle, mirrored).
    if (!sameBits(dt, state_.processNoiseDt)) {  // dt > 0 here: the bits compare as the values
        const S halfDt = half(dt);  // Δt/2 on the bits (quaternion.hpp): formed at every step on a board, whose Δt varies
        state_.processNoise = halfDt * halfDt * coefficients_.gyroscopeVariance;
        state_.processNoiseDiagonal = state_.processNoise + processNoiseFloor<S>();
        state_.processNoiseDt = dt;
    }
    const S c = state_.processNoise;
    const S diagonal = state_.processNoiseDiagonal;
    // Written out on the upper triangle (above): the same 14 products and 14 sums as a loop over it,
    // without the loop's index arithmetic and address computations (AVR: ~300 cycles).
    const S x0 = state_.qInFrame(0), x1 = state_.qInFrame(1), x2 = state_.qInFrame(2), x3 = state_.qInFrame(3);
    const S cx0 = c * x0, cx1 = c * x1, cx2 = c * x2, cx3 = c * x3;
    Matrix4& P = state_.P;
    P(0, 0) += diagonal - cx0 * x0;
    P(0, 1) -= cx0 * x1;
    P(1, 1) += diagonal - cx1 * x1;
    P(0, 2) -= cx0 * x2;
    P(1, 2) -= cx1 * x2;
    P(2, 2) += diagonal - cx2 * x2;
    P(0, 3) -= cx0 * x3;
    P(1, 3) -= cx1 * x3;
    P(2, 3) -= cx2 * x3;
    P(3, 3) += diagonal - cx3 * x3;
}

template <typename S> S AquaKalmanFilterT<S>::lowPassAccelerometer(const Vector3& acc, S acc2, S dt) {
    // Returns the squared norm deviation the weighting uses, max(Δ², ⟨Δ²⟩), and updates ā.
    // acc2 = |a|², the sample's (a rotation keeps it; the screening computed it).
    const S deviation = std::sqrt(acc2) - S(parameters_.gravity);
    const S deviation2 = deviation * deviation;
    // dt ≥ 0 and τ_a ≥ 0 here: their sign tests on the bits.
    if (!state_.accLowPassValid || !positiveValue(dt) || !positiveValue(coefficients_.inverseAccelerometerTimeConstant)) {
        state_.accLowPass = acc;
        state_.deviationLowPass = deviation2;
        state_.accLowPassValid = true;
        return deviation2;
    }
    if (!sameBits(dt, state_.accAlphaDt)) {
        // 1 − exp(−Δt/τ_a) by low_pass.hpp: a board's Δt differs by microseconds at every step, so
        // this is formed at every step (its series in float: no exp() and no division).
        state_.accAlpha = lowPassCoefficient<S>(dt * coefficients_.inverseAccelerometerTimeConstant);
        state_.accAlphaDt = dt;
    }
    Vector3& lowPass = state_.accLowPass;
    const S alpha = state_.accAlpha;
    for (int i = 0; i < 3; ++i) lowPass(i) += alpha * (acc(i) - lowPass(i));
    state_.deviationLowPass += state_.accAlpha * (deviation2 - state_.deviationLowPass);
    return exceedsNonNegative(state_.deviationLowPass, deviation2) ? state_.deviationLowPass : deviation2;  // std::max of squares
}

template <typename S>
uint16_t AquaKalmanFilterT<S>::correct(const Vector3& rawAcc, const Vector3* mag, S rawAcc2, S mag2, S dt) {
    uint16_t flags = 0;
    // The correction is taken in the frame c (header comment): the samples turned into it, the
    // predicted earth axes there the rows of R(x̃), and AQUA of the turned samples is z ⊗ c* (the
    // attitude two vectors fix does not depend on the frame they are given in). Two samples to
    // turn: R(c) formed once (9 multiplications) and applied twice costs less than two rotations
    // by the quaternion (15 each).
    Vector3 field;
    Vector3 turnedAcc;
    if (mag != nullptr) {
        const Matrix3T<S> r = quat::toRotationMatrix<S>(state_.frame);
        const Vector3& m = *mag;
        turnedAcc = Vector3(r(0, 0) * rawAcc(0) + r(0, 1) * rawAcc(1) + r(0, 2) * rawAcc(2),
                            r(1, 0) * rawAcc(0) + r(1, 1) * rawAcc(1) + r(1, 2) * rawAcc(2),
                            r(2, 0) * rawAcc(0) + r(2, 1) * rawAcc(1) + r(2, 2) * rawAcc(2));
        field = Vector3(r(0, 0) * m(0) + r(0, 1) * m(1) + r(0, 2) * m(2), r(1, 0) * m(0) + r(1, 1) * m(1) + r(1, 2) * m(2),
                        r(2, 0) * m(0) + r(2, 1) * m(1) + r(2, 2) * m(2));
    } else {
        turnedAcc = quat::rotateByUnit<S>(state_.frame, rawAcc);
    }
    const S deviation2 = lowPassAccelerometer(turnedAcc, rawAcc2, dt);
    const Vector3& acc = state_.accLowPass;
    const S acc2 = acc(0) * acc(0) + acc(1) * acc(1) + acc(2) * acc(2);  // |ā|², for AQUA, the weighting and R_k
    const Vector4& x = state_.qInFrame;
    // The predicted earth axes in the frame c are rows of R(x̃) (quaternion.hpp's formula), each
    // entry 2 (…) or 1 − 2 (…): the sum first, then doubled on its bits (twice(), quaternion.hpp: the
    // same bits as an addition of it to itself, without a float operation).
    AquaSolutionT<S> aqua;
    S quarterFieldVariance = S(0);
    bool haveField = false;
    if (mag != nullptr) {
        const S up0 = x(1) * x(3) - x(0) * x(2), up1 = x(2) * x(3) + x(0) * x(1), up2 = x(1) * x(1) + x(2) * x(2);
        const Vector3 up(twice(up0), twice(up1), S(1) - twice(up2));  // R(x̃)ᵀ e_z
        const S fieldNorm2 = mag2;  // |R(c) m|² = |m|²
        const S vertical = up(0) * field(0) + up(1) * field(1) + up(2) * field(2);  // the field's up component, predicted
        const S horizontal2 = fieldNorm2 - vertical * vertical;
        constexpr S ratio2 = aquaMinimumHorizontalFieldRatio<S>() * aquaMinimumHorizontalFieldRatio<S>();
        if (exceedsNonNegative(horizontal2, ratio2 * fieldNorm2)) {  // horizontal2 > r² |m|², on the bits
            AquaStatus status;
            if (parameters_.levelFieldWithPrediction) {
                // The field's horizontal part in the predicted earth frame: AQUA with it takes
                // heading from the magnetometer and tilt from the accelerometer alone (header
                // comment). Its heading variance, σ_m² / |m_h|², follows from its length (below).
                const Vector3 levelled(field(0) - vertical * up(0), field(1) - vertical * up(1), field(2) - vertical * up(2));
                status = aquaUnnormalised<S>(acc, acc2, levelled, aqua);
            } else {
                status = aquaUnnormalised<S>(acc, acc2, field, aqua);  // Valenti: the raw field
            }
            haveField = status == AquaStatus::Ok;
            // The disturbance factor for the dip against ā, sin(dip) = −(m · ā)/(|m| |ā|) (ā: up,
            // magnetic_disturbance.hpp), with the |ā| AQUA has just taken: one square root (|m|) where
            // update() takes two and a product. (ā is finite and longer than 0 here, so AQUA took it.)
            if (status != AquaStatus::AccelerometerInvalid) {
                bool disturbed = false;
                const S fieldAlongUp = (field(0) * acc(0) + field(1) * acc(1) + field(2) * acc(2)) / aqua.accelerometerNorm;
                const S disturbance = magneticDisturbance_.updateUnitUp(fieldAlongUp, std::sqrt(fieldNorm2), dt, disturbed);
                if (disturbed) flags |= kFlagMagnetometerDisturbed;
                quarterFieldVariance = coefficients_.quarterMagnetometerVariance * disturbance;
            }
        }
        if (!haveField) flags |= kFlagMagnetometerDegenerate;
    }
    if (!haveField) {
        // 6D: the predicted north stands in for the field (header comment).
        const S north0 = x(1) * x(2) + x(0) * x(3), north1 = x(1) * x(1) + x(3) * x(3),
                north2 = x(2) * x(3) - x(0) * x(1);
        const Vector3 north(twice(north0), S(1) - twice(north1), twice(north2));  // R(x̃)ᵀ e_y
        quarterFieldVariance = coefficients_.quarterHeadingVariance6D;
        haveField = aquaUnnormalised<S>(acc, acc2, north, aqua) == AquaStatus::Ok;
    }
    if (!haveField) return flags | kFlagCorrectionSkipped;

    // R_k in the tangent basis of z_k (header comment): earth-frame rotation errors E of AQUA's
    // z = exp(E/2) ⊗ z_true. Tilt (E_east, E_north): variance σ_a²/|ā|² each, independent; heading
    // E_up = γ E_north + η, γ = l_z/|l_h| (the levelled field's slope) and var η = σ_f²/|l_h|².
    // Each clipped at 1 rad², which says "no information" (more only spreads P + R beyond float).
    // Computed as a quarter of each (¼ var, below) from the quartered coefficients: the same bits
    // as ¼ · min(var, 1) without the two multiplications.
    S quarterAccVariance = coefficients_.quarterAccelerometerVariance;
    if (positiveValue(coefficients_.inverseDeviationScaleSquared)) {  // > 0: it is ≥ 0, on the bits
        quarterAccVariance *= S(1) + deviation2 * coefficients_.inverseDeviationScaleSquared;
    }
    const S quarterMaximum = S(0.25) * maximumDirectionVariance<S>();
    const S quarterTilt = smallerNonNegative(quarterAccVariance / acc2, quarterMaximum);  // ¼ var_tilt
    const S inverseHorizontal = S(1) / aqua.levelledFieldHorizontal;
    const S slope = aqua.levelledFieldVertical * inverseHorizontal;
    const S fieldScale = aqua.accelerometerScale * inverseHorizontal;  // 1/|l_h| in f's units
    const S quarterHeading = smallerNonNegative(quarterFieldVariance * fieldScale * fieldScale, quarterMaximum);  // ¼ var η

    // Three scalar updates along h_i = e_i ⊗ z̃ (e_i the earth axes as pure quaternions), in the
    // frame c: z̃ = z ⊗ c*. z is AQUA's up to a positive scale n² = |z̃|²; hᵀz̃ = 0, and scaling h
    // by n scales the noise variance (δz = ½ E ⊗ z: var/4, plus the floor) by n². The noise of
    // (y_north, y_up) is correlated by the slope, [[t, s], [s, u]] with t = ¼ var_tilt + floor,
    // s = ¼ γ var_tilt, u = ¼ (γ² var_tilt + var η) + floor: y_up − (s/t) y_north is independent of
    // y_north, with variance u − s²/t. Independent scalar measurements, taken one after the other,
    // are the batch update exactly.
    const Vector4& zt = aqua.q;
    const S a = zt(0), b = zt(1), c = zt(2), d = zt(3);
    const S n2 = aqua.squaredNorm;  // |z̃|², from AQUA's factors (aqua.hpp): no sum of four squares
    const Vector4 east(-b, a, -d, c), north(-c, d, a, -b), upAxis(-d, -c, b, a);
    const S tiltNoise = quarterTilt + measurementNoiseFloor<S>();
    const S coupling = slope * quarterTilt;
    const S decorrelation = coupling / tiltNoise;
    const S headingNoise = (slope - decorrelation) * coupling + quarterHeading + measurementNoiseFloor<S>();
    Vector4 q = state_.qInFrame;
    const S tiltR = tiltNoise * n2;
    if (!scalarUpdate<S>(state_.P, q, east, tiltR) || !scalarUpdate<S>(state_.P, q, north, tiltR) ||
        !scalarUpdate<S>(state_.P, q,
                         Vector4(upAxis(0) - decorrelation * north(0), upAxis(1) - decorrelation * north(1),
                                 upAxis(2) - decorrelation * north(2), upAxis(3) - decorrelation * north(3)),
                         headingNoise * n2)) {
        // P has lost its meaning in this precision: start it again from P₀ (the attitude is kept)
        // rather than skip every correction from now on.
        state_.P = Matrix4::Identity() * S(parameters_.initialCovariance);
        return flags | kFlagCorrectionSkipped;
    }
    // Back onto the unit sphere. A correction moves x̃ mostly along the sphere (P has next to no
    // variance along x̃), so |q|² is within 1e-5 of 1 on all but large corrections: there the series
    // of normalisedNearUnit (quaternion.hpp) is q/|q| to < 4e-16, without a square root and a division.
    const S norm2 = quat::squaredNorm4<S>(q);
    if (!isFiniteValue(norm2) || !positiveValue(norm2)) return flags | kFlagCorrectionSkipped;
    state_.qInFrame = quat::normalisedNearUnit<S>(q, norm2);
    return flags;
}

template <typename S> bool AquaKalmanFilterT<S>::initialise(const Vector3& acc, const Vector3* mag) {
    Vector4 q;
    if (!aquaAttitude<S>(acc, mag, q)) return false;
    setAttitude(q);
    state_.P = Matrix4::Identity() * S(parameters_.initialCovariance);
    state_.initialized = true;
    return true;
}

template class AquaKalmanFilterT<float>;
template class AquaKalmanFilterT<double>;

}  // namespace strapdown
