#include "core/magnetic_disturbance.hpp"

#include <algorithm>
#include <cmath>

namespace strapdown {

template <typename S> MagneticDisturbanceT<S>::MagneticDisturbanceT(const MagneticDisturbanceParameters& parameters) {
    setParameters(parameters);
}

template <typename S> void MagneticDisturbanceT<S>::setParameters(const MagneticDisturbanceParameters& p) {
    inverseNormScaleSquared_ = p.normDeviationScale > 0.0f ? S(1) / (S(p.normDeviationScale) * S(p.normDeviationScale)) : S(0);
    inverseDipScaleSquared_ = p.dipDeviationScale > 0.0f ? S(1) / (S(p.dipDeviationScale) * S(p.dipDeviationScale)) : S(0);
    timeConstant_ = p.referenceTimeConstant > 0.0f ? S(p.referenceTimeConstant) : S(1);
    alphaDt_ = S(-1);
}

template <typename S> void MagneticDisturbanceT<S>::reset() {
    referenceValid_ = false;
    normReference_ = S(0);
    sinDipReference_ = S(0);
}

template <typename S> S MagneticDisturbanceT<S>::update(const Vector3& up, const Vector3& mag, S dt, bool& disturbed) {
    disturbed = false;
    if (!enabled()) return S(1);
    const S norm = mag.norm();
    return weigh(norm, -mag.dot(up) / (norm * up.norm()), dt, disturbed);
}

template <typename S>
S MagneticDisturbanceT<S>::updateUnitUp(const Vector3& unitUp, const Vector3& mag, S magNorm, S dt, bool& disturbed) {
    disturbed = false;
    if (!enabled()) return S(1);
    return weigh(magNorm, -mag.dot(unitUp) / magNorm, dt, disturbed);
}

template <typename S> S MagneticDisturbanceT<S>::weigh(S norm, S sinDip, S dt, bool& disturbed) {
    if (!referenceValid_) {
        normReference_ = norm;
        sinDipReference_ = sinDip;
        referenceValid_ = true;
        return S(1);
    }
    const S dn = norm - normReference_;
    const S dSinDip = sinDip - sinDipReference_;
    // A change of sin(dip) by δ is a dip change of about δ / cos(dip) rad (spares an atan2).
    const S cosDip = std::sqrt(std::max(S(1) - sinDip * sinDip, S(1e-4)));
    const S dDip = dSinDip / cosDip;
    const S d = dn * dn * inverseNormScaleSquared_ + dDip * dDip * inverseDipScaleSquared_;
    const S factor = (S(1) + d) * (S(1) + d);
    disturbed = d > S(1);
    if (dt > S(0)) {
        if (dt != alphaDt_) {
            alpha_ = S(1) - std::exp(-dt / timeConstant_);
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
