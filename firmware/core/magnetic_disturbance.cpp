#include "core/magnetic_disturbance.hpp"

#include "core/low_pass.hpp"
#include "core/sample_checks.hpp"

#include <algorithm>
#include <cmath>

namespace strapdown {

namespace {
constexpr MagneticDisturbanceParameters kDisturbanceDefaults{};
}  // namespace

template <typename S> MagneticDisturbanceT<S>::MagneticDisturbanceT() {
    set(kDisturbanceDefaults.normDeviationScale, kDisturbanceDefaults.dipDeviationScale,
        kDisturbanceDefaults.referenceTimeConstant);
    reset();
}

template <typename S> MagneticDisturbanceT<S>::MagneticDisturbanceT(const MagneticDisturbanceParameters& parameters) {
    setParameters(parameters);
    reset();
}

template <typename S> void MagneticDisturbanceT<S>::setParameters(const MagneticDisturbanceParameters& p) {
    set(p.normDeviationScale, p.dipDeviationScale, p.referenceTimeConstant);
}

template <typename S>
void MagneticDisturbanceT<S>::set(float normDeviationScale, float dipDeviationScale, float referenceTimeConstant) {
    inverseNormScaleSquared_ = inverseSquareOrZero<S>(normDeviationScale);
    inverseDipScaleSquared_ = inverseSquareOrZero<S>(dipDeviationScale);
    // Either > 0, by the bits (neither is NaN: 1/x² of a positive x, or 0).
    enabled_ = positiveValue(inverseNormScaleSquared_) || positiveValue(inverseDipScaleSquared_);
    inverseTimeConstant_ = referenceTimeConstant > 0.0f ? S(1) / S(referenceTimeConstant) : S(1);  // 1/τ_ref (τ ≤ 0: 1 s)
    alphaDt_ = S(-1);
}

template <typename S> void MagneticDisturbanceT<S>::reset() {
    referenceValid_ = false;
    normReference_ = S(0);
    sinDipReference_ = S(0);
}

template <typename S> S MagneticDisturbanceT<S>::update(const Vector3& up, const Vector3& mag, S dt, bool& disturbed) {
    return update(up, up.squaredNorm(), mag, mag.squaredNorm(), dt, disturbed);
}

template <typename S>
S MagneticDisturbanceT<S>::update(const Vector3& up, S up2, const Vector3& mag, S mag2, S dt, bool& disturbed) {
    disturbed = false;
    if (!enabled_) return S(1);
    const S norm = std::sqrt(mag2);
    return weigh(norm, -mag.dot(up) / (norm * std::sqrt(up2)), dt, disturbed);
}

template <typename S> S MagneticDisturbanceT<S>::updateUnitUp(S fieldAlongUp, S magNorm, S dt, bool& disturbed) {
    disturbed = false;
    if (!enabled_) return S(1);
    return weigh(magNorm, -fieldAlongUp / magNorm, dt, disturbed);
}

template <typename S>
S MagneticDisturbanceT<S>::updateUnitUp(S fieldAlongUp, S magNorm, S inverseCosDip2, S dt, bool& disturbed) {
    disturbed = false;
    if (!enabled_) return S(1);
    const S sinDip = -fieldAlongUp / magNorm;
    if (adoptFirst(magNorm, sinDip)) return S(1);
    const S dn = magNorm - normReference_;
    const S dSinDip = sinDip - sinDipReference_;
    // The general form's floor, cos² dip ≥ 1e-4, as 1/cos² ≤ 1e4: a bit test (the value is positive).
    const S inverseCos2 = magnitudeBelow(inverseCosDip2, S(1e4)) ? inverseCosDip2 : S(1e4);
    const S d = dn * dn * inverseNormScaleSquared_ + dSinDip * dSinDip * inverseCos2 * inverseDipScaleSquared_;
    return follow(d, dn, dSinDip, dt, positiveValue(dt), disturbed);
}

template <typename S> bool MagneticDisturbanceT<S>::adoptFirst(S norm, S sinDip) {
    if (referenceValid_) return false;
    normReference_ = norm;
    sinDipReference_ = sinDip;
    referenceValid_ = true;
    return true;
}

template <typename S> S MagneticDisturbanceT<S>::weigh(S norm, S sinDip, S dt, bool& disturbed) {
    if (adoptFirst(norm, sinDip)) return S(1);
    const S dn = norm - normReference_;
    const S dSinDip = sinDip - sinDipReference_;
    // A change of sin(dip) by δ is a dip change of about δ / cos(dip) rad (spares an atan2); only
    // its square enters d, (δ / cos dip)² = δ² / (1 − sin² dip), so no square root is taken (cos²
    // floored at 1e-4: cos dip at 0.01, as before).
    const S cosDip2 = std::max(S(1) - sinDip * sinDip, S(1e-4));
    const S d = dn * dn * inverseNormScaleSquared_ + dSinDip * dSinDip / cosDip2 * inverseDipScaleSquared_;
    return follow(d, dn, dSinDip, dt, dt > S(0), disturbed);
}

template <typename S>
S MagneticDisturbanceT<S>::follow(S d, S dn, S dSinDip, S dt, bool dtPositive, bool& disturbed) {
    const S factor = (S(1) + d) * (S(1) + d);
    // d > 1 on the bits: d ≥ 0 (a sum of squares times non-negative scales, the samples finite),
    // so above 1 is above 1's bits as integers: no soft-float comparison.
    disturbed = exceedsNonNegative(d, S(1));
    if (dtPositive) {
        // dt > 0 and alphaDt_ (−1 or an earlier dt) are neither NaN nor zero: equal as their bits,
        // an integer comparison rather than a soft-float one.
        if (!sameBits(dt, alphaDt_)) {
            // formed at nearly every step on a board, whose Δt differs by microseconds (low_pass.hpp)
            alpha_ = lowPassCoefficient<S>(dt * inverseTimeConstant_);
            alphaDt_ = dt;
        }
        const S alpha = alpha_ / factor;
        normReference_ += alpha * dn;
        sinDipReference_ += alpha * dSinDip;
    }
    return factor;
}

template class MagneticDisturbanceT<float>;
template class MagneticDisturbanceT<double>;

}  // namespace strapdown
