#include "core/multiplicative_kalman_filter.hpp"

#include <cmath>

#include "core/aqua.hpp"
#include "core/sample_checks.hpp"

namespace strapdown {
namespace {

template <typename S> constexpr S pi() { return S(3.14159265358979323846); }

// atan2(y, x) for x > 0 and |y| ≤ 0.1 x by its series (error < 2e-9), else std::atan2: almost every
// innovation is small, and this is the hottest transcendental of the update.
template <typename S> S angleOf(S y, S x) {
    if (x > S(0) && std::abs(y) <= S(0.1) * x) {
        const S t = y / x, t2 = t * t;
        return t * (S(1) - t2 * (S(1) / S(3) - t2 * (S(1) / S(5) - t2 / S(7))));
    }
    return std::atan2(y, x);
}

}  // namespace

template <typename S>
MultiplicativeKalmanFilterT<S>::MultiplicativeKalmanFilterT(const MultiplicativeKalmanFilterParameters& parameters) {
    setParameters(parameters);
    reset();
}

template <typename S> void MultiplicativeKalmanFilterT<S>::setParameters(const MultiplicativeKalmanFilterParameters& p) {
    parameters_ = p;
    coefficients_.gyroscopeVariance = S(p.gyroscopeNoise) * S(p.gyroscopeNoise);
    coefficients_.biasVariancePerSecond = S(p.biasRandomWalk) * S(p.biasRandomWalk);
    const S tiltSigma = S(p.accelerometerNoise) / S(p.gravity);
    coefficients_.accelerometerVariance = tiltSigma * tiltSigma;
    coefficients_.inverseDeviationScaleSquared =
        p.accelerationDeviationScale > 0.0f ? S(1) / (S(p.accelerationDeviationScale) * S(p.accelerationDeviationScale)) : S(0);
    coefficients_.accelerometerRobustness = S(p.accelerometerRobustness);
    coefficients_.magnetometerVariance = S(p.magnetometerNoise) * S(p.magnetometerNoise);
    coefficients_.magnetometerRobustness = S(p.magnetometerRobustness);
    coefficients_.restVariance = S(p.restGyroscopeNoise) * S(p.restGyroscopeNoise);

    RestDetectionParameters rest;
    rest.gyroscopeThreshold = p.restGyroscopeThreshold;
    rest.accelerometerThreshold = p.restAccelerometerThreshold;
    rest.minimumTime = p.restMinimumTime;
    rest.maximumBias = p.maximumGyroscopeBias;
    rest.gravity = p.gravity;
    rest_.setParameters(rest);
    MagneticDisturbanceParameters magnetic;
    magnetic.normDeviationScale = p.magneticNormDeviationScale;
    magnetic.dipDeviationScale = p.magneticDipDeviationScale;
    magnetic.referenceTimeConstant = p.magneticReferenceTimeConstant;
    magneticDisturbance_.setParameters(magnetic);
}

template <typename S> void MultiplicativeKalmanFilterT<S>::reset() {
    state_.q = quat::identity<S>();
    state_.b.setZero();
    state_.P.setZero();
    state_.dx.setZero();
    state_.initialized = false;
    state_.flags = 0;
    rest_.reset();
    magneticDisturbance_.reset();
}

template <typename S> bool MultiplicativeKalmanFilterT<S>::setQuaternion(const Vector4& q) {
    const S norm = q.norm();
    if (!std::isfinite(norm) || !(norm > S(0))) return false;
    state_.q = q / norm;
    if (!state_.initialized) {
        initialise(Vector3(S(0), S(0), S(1)), nullptr);  // sets P and b; q is set again below
        state_.q = q / norm;
    }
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
    AquaStatus status = AquaStatus::MagnetometerInvalid;
    if (mag != nullptr) status = aqua9D<S>(acc, *mag, q);
    if (status != AquaStatus::Ok && aqua6D<S>(acc, q) != AquaStatus::Ok) return false;
    state_.q = q;
    state_.b.setZero();
    state_.dx.setZero();
    state_.P.setZero();
    const S tilt = S(parameters_.initialTiltSigma), heading = S(parameters_.initialHeadingSigma);
    const S bias = S(parameters_.initialBiasSigma);
    state_.P.diagonal() << tilt * tilt, tilt * tilt, heading * heading, bias * bias, bias * bias, bias * bias;
    state_.initialized = true;
    return true;
}

template <typename S>
uint16_t MultiplicativeKalmanFilterT<S>::step(const Vector3& gyr, const Vector3& acc, const Vector3* mag, S dt) {
    uint16_t flags = 0;
    const bool accOk = normWithin<S>(acc, parameters_.minimumAcceleration, parameters_.maximumAcceleration);
    if (!accOk) flags |= kFlagAccelerometerRejected;
    const Vector3* usableMag = mag;
    if (mag == nullptr) {
        flags |= kFlagMagnetometerAbsent;
    } else if (!normWithin<S>(*mag, parameters_.minimumMagneticField, parameters_.maximumMagneticField)) {
        flags |= kFlagMagnetometerRejected;
        usableMag = nullptr;
    }
    if (!state_.initialized) {
        if (accOk && initialise(acc, usableMag)) flags |= kFlagInitialized | kFlagInitializedNow;
        state_.flags = flags;
        return flags;
    }

    const bool dtOk = timeStepValid<S>(dt, parameters_.maximumTimeStep);
    const bool gyrOk = normWithin<S>(gyr, 0.0f, parameters_.maximumAngularRate);
    if (!dtOk) flags |= kFlagTimeStepRejected;
    if (!gyrOk) flags |= kFlagGyroscopeRejected;
    if (dtOk && gyrOk) predict(gyr, dt);

    if (accOk) {
        flags |= correctTilt(acc);
        if (usableMag != nullptr) flags |= correctHeading(acc, *usableMag, dtOk ? dt : S(0));
        if (dtOk && gyrOk && rest_.update(gyr, acc, dt)) {
            flags |= kFlagAtRest;
            correctBiasAtRest(gyr);
        }
    }
    inject();

    if (!state_.q.allFinite() || !state_.b.allFinite() || !state_.P.allFinite()) {
        // Cannot happen with finite inputs; if it ever does, start again rather than stream NaN.
        flags |= kFlagNumericalReset;
        reset();
        if (accOk) initialise(acc, usableMag);
    }
    if (state_.initialized) flags |= kFlagInitialized;
    state_.flags = flags;
    return flags;
}

template <typename S> void MultiplicativeKalmanFilterT<S>::predict(const Vector3& gyr, S dt) {
    state_.q = quat::multiply<S>(state_.q, quat::fromRotationVector<S>((gyr - state_.b) * dt)).normalized();
    // Φ = [[I, G], [0, I]] with G = −R(q) Δt, written out by blocks of P.
    const Matrix3T<S> G = quat::toRotationMatrix<S>(state_.q) * (-dt);
    auto Ptt = state_.P.template topLeftCorner<3, 3>();
    auto Ptb = state_.P.template topRightCorner<3, 3>();
    auto Pbt = state_.P.template bottomLeftCorner<3, 3>();
    auto Pbb = state_.P.template bottomRightCorner<3, 3>();
    const Matrix3T<S> GPbb = G * Pbb;
    const Matrix3T<S> GPbt = G * Pbt;
    const Matrix3T<S> newPtt = Ptt + GPbt + GPbt.transpose() + GPbb * G.transpose();
    const Matrix3T<S> newPtb = Ptb + GPbb;
    Ptt = newPtt;
    Ptb = newPtb;
    Pbt = newPtb.transpose();
    Ptt.diagonal().array() += coefficients_.gyroscopeVariance * dt * dt;
    Pbb.diagonal().array() += coefficients_.biasVariancePerSecond * dt;
    // Without heading information the heading variance would grow for ever: cap it at π² by
    // scaling its row and column (D P D keeps P positive definite).
    const S cap = pi<S>() * pi<S>();
    if (state_.P(2, 2) > cap) {
        const S scale = std::sqrt(cap / state_.P(2, 2));
        state_.P.row(2) *= scale;
        state_.P.col(2) *= scale;
    }
}

template <typename S>
bool MultiplicativeKalmanFilterT<S>::scalarUpdate(int index, S innovation, S variance, S robustness, bool headingOnly,
                                                  bool keepBias) {
    // The measurement is δx[index] + noise; `innovation` is taken against the state before this
    // step's corrections, so the corrections already made in this step are subtracted first.
    const S nu = innovation - state_.dx(index);
    const S prior = state_.P(index, index);
    // Redescending weight: the variance grows with the squared innovation, r + κ ν², so a large
    // innovation (an acceleration, a magnet) moves the estimate by P/(κ ν) and less the larger it
    // is. (κ = 1 is what AQUA-KF does implicitly: there the unit variance along the measured
    // quaternion has a tangent part of sin(θ/2) at the prediction.)
    S r = variance + robustness * nu * nu;
    const bool gated = nu * nu > S(9) * (prior + variance);  // beyond 3 σ: an outlier
    const S s = prior + r;
    if (!(s > S(0))) return gated;
    Vector6 k = state_.P.col(index) / s;
    // A field sample may only turn heading: zero inclination rows, and zero bias rows too, since a
    // bias learned from a disturbed field would tilt the attitude once the body turns (the bias is
    // observable from the accelerometer and at rest). A gated sample is an outlier whose error is
    // not white: it may nudge the attitude, never the bias, which would keep it.
    const bool zeroTilt = headingOnly, zeroBias = headingOnly || gated || keepBias;
    if (!zeroTilt && !zeroBias) {
        state_.dx += k * nu;
        state_.P -= (state_.P.col(index) * state_.P.row(index)) / s;  // optimal gain: P − P h hᵀ P / s
    } else {
        if (zeroTilt) k(0) = k(1) = S(0);
        if (zeroBias) k(3) = k(4) = k(5) = S(0);
        state_.dx += k * nu;
        // Any gain: the Joseph form (I − k hᵀ) P (I − k hᵀ)ᵀ + r k kᵀ.
        const Matrix6 X = state_.P - k * state_.P.row(index);
        state_.P = X - X.col(index) * k.transpose() + r * (k * k.transpose());
    }
    state_.P = (state_.P + state_.P.transpose()) * S(0.5);
    return gated;
}

template <typename S> uint16_t MultiplicativeKalmanFilterT<S>::correctTilt(const Vector3& acc) {
    const S norm = acc.norm();
    const Vector3 up = quat::toRotationMatrix<S>(state_.q) * (acc / norm);  // measured up, earth frame
    // Innovation: up × e_z = (u_y, −u_x, 0), the rotation taking `up` onto e_z scaled to sin θ
    // rather than θ. Saturating like this (as AQUA-KF's chordal update does) measurably beats the
    // exact angle under sustained acceleration (BROAD fast translation: 2.8° vs 4.1° inclination),
    // and it is the same to first order.
    S variance = coefficients_.accelerometerVariance * S(parameters_.gravity) * S(parameters_.gravity) / (norm * norm);
    if (coefficients_.inverseDeviationScaleSquared > S(0)) {
        const S deviation = norm - S(parameters_.gravity);
        variance *= S(1) + deviation * deviation * coefficients_.inverseDeviationScaleSquared;
    }
    const S robustness = coefficients_.accelerometerRobustness;
    // Only a specific force close to g may teach the bias: under acceleration the tilt error is not
    // white, and a bias learned from it would stay long after the motion.
    const bool keepBias = std::abs(norm - S(parameters_.gravity)) > S(parameters_.motionBiasAccelerationThreshold);
    const bool gx = scalarUpdate(0, up(1), variance, robustness, false, keepBias);
    const bool gy = scalarUpdate(1, -up(0), variance, robustness, false, keepBias);
    return (gx || gy) ? uint16_t(kFlagAccelerometerDisturbed) : uint16_t(0);
}

template <typename S>
uint16_t MultiplicativeKalmanFilterT<S>::correctHeading(const Vector3& acc, const Vector3& mag, S dt) {
    const Matrix3T<S> R = quat::toRotationMatrix<S>(state_.q);
    const Vector3 l = R * mag;  // field in the earth frame
    const S horizontal2 = l(0) * l(0) + l(1) * l(1);
    const S minimum = aquaMinimumHorizontalFieldRatio<S>();
    if (!(horizontal2 > minimum * minimum * mag.squaredNorm())) return kFlagMagnetometerDegenerate;
    bool disturbed = false;
    // The dip against the estimate's vertical: the tilt is well known here (initialised by AQUA,
    // corrected every sample), while the accelerometer's own vertical is off under acceleration.
    const S factor = magneticDisturbance_.update(Vector3(R.row(2).transpose()), mag, dt, disturbed);
    (void)acc;
    // Rotation about up turning (l_x, l_y) onto north (+y): ψ = atan2(l_x, l_y), or sin ψ.
    const S psi = parameters_.saturatingHeadingInnovation ? l(0) / std::sqrt(horizontal2) : angleOf<S>(l(0), l(1));
    const bool gated = scalarUpdate(2, psi, coefficients_.magnetometerVariance * factor / horizontal2,
                                    coefficients_.magnetometerRobustness, true, true);
    return (disturbed || gated) ? uint16_t(kFlagMagnetometerDisturbed) : uint16_t(0);
}

template <typename S> void MultiplicativeKalmanFilterT<S>::correctBiasAtRest(const Vector3& gyr) {
    // Still: the gyroscope reads its bias. ν = ω − b for each axis (no gate: rest is already a test).
    for (int i = 0; i < 3; ++i) scalarUpdate(3 + i, gyr(i) - state_.b(i), coefficients_.restVariance, S(0), false, false);
}

template <typename S> void MultiplicativeKalmanFilterT<S>::inject() {
    const Vector3 dtheta = state_.dx.template head<3>();
    if (dtheta.squaredNorm() > S(0))
        state_.q = quat::multiply<S>(quat::fromRotationVector<S>(dtheta), state_.q).normalized();
    state_.b += state_.dx.template tail<3>();
    const S limit = S(parameters_.maximumGyroscopeBias);
    for (int i = 0; i < 3; ++i) state_.b(i) = state_.b(i) > limit ? limit : (state_.b(i) < -limit ? -limit : state_.b(i));
    state_.dx.setZero();
}

template class MultiplicativeKalmanFilterT<float>;
template class MultiplicativeKalmanFilterT<double>;

}  // namespace strapdown
