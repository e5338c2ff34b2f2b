// Magnetic disturbance weighting, shared by the estimators: how far the measured field departs
// from the local earth field, as a factor on the magnetometer's measurement variance.
//
// The reference is the field's norm and dip angle, learned from the samples themselves: it starts
// at the first sample and follows with time constant τ_ref, a disturbed sample moving it less the
// more disturbed it is (so a passing magnet barely moves it, a new place is adopted in a few τ_ref).
// The dip is measured against an "up" direction in the body frame, sin(dip) = −m·û/|m| (positive
// down), which the caller chooses: the accelerometer (never fooled by a wrong estimate, but by
// linear acceleration) or the estimate's own vertical (the reverse).
//
//   d = (Δ|m| / δ_|m|)² + (Δdip / δ_dip)²,   factor = (1 + d)²
//
// Squared, so that a field far off (a magnet) is all but ignored while small departures (noise, a
// slightly wrong calibration) keep most of their weight.
#pragma once

#include "core/quaternion.hpp"

namespace strapdown {

struct MagneticDisturbanceParameters {
    float normDeviationScale = 2.0f;      // δ_|m|, µT; 0 = norm not checked
    // δ_dip, rad; 0 = dip not checked. 0.3 rad (17°) is three times the dip's scatter in BROAD's
    // undisturbed motion (1–5°, calibration residue and sensor timing), so an undisturbed field
    // keeps its weight while a magnet's dip change of tens of degrees is down-weighted early
    // (BROAD dev, attached magnet: MEKF 1.95° → 1.66°, AQUA-KF 2.42° → 1.98°; 0.6 before issue 16).
    float dipDeviationScale = 0.3f;
    float referenceTimeConstant = 30.0f;  // τ_ref, s
};

template <typename Scalar> class MagneticDisturbanceT {
public:
    using Vector3 = Vector3T<Scalar>;

    // The defaults of MagneticDisturbanceParameters, taken field by field from a constexpr instance
    // so that avr-gcc keeps no RAM (.data) image of the struct to copy from.
    MagneticDisturbanceT();
    explicit MagneticDisturbanceT(const MagneticDisturbanceParameters& parameters);
    void setParameters(const MagneticDisturbanceParameters& parameters);
    // The same, field by field (as RestDetectorT::set).
    void set(float normDeviationScale, float dipDeviationScale, float referenceTimeConstant);
    void reset();

    // Variance factor (≥ 1) for one finite sample: `up` (any length > 0) and m [µT] in the body
    // frame; Δt [s]. Updates the reference. `disturbed` is set when d > 1 (one deviation scale).
    Scalar update(const Vector3& up, const Vector3& mag, Scalar dt, bool& disturbed);
    // The same with |up|² = up2 and |m|² = mag2 given (a filter that has them spares two squared norms).
    Scalar update(const Vector3& up, Scalar up2, const Vector3& mag, Scalar mag2, Scalar dt, bool& disturbed);
    // The same for a unit `up` given as the field's component along it, m · û [µT], and a known
    // |m| = magNorm [µT] (no square root here; the caller forms m · û as it holds û: AQUA-KF from
    // AQUA's |a|).
    Scalar updateUnitUp(Scalar fieldAlongUp, Scalar magNorm, Scalar dt, bool& disturbed);
    // The same with 1/cos² dip = |m|² / |m_h|² given too (m_h = m − (m · û) û, the horizontal part),
    // which a caller that levels the field has (the MEKF: its rotation matrix's rows give m · û and
    // m_h, and 1/|m_h|² serves its heading's variance too): no square root here, and no division
    // for the dip's weight. cos² dip = 1 − sin² dip = |m_h|² / |m|² (|m|² = (m · û)² + |m_h|²), to
    // rounding; floored at 1e-4 as the general form's, on the bits (1/cos² at most 1e4). Δt ≥ 0 and
    // not NaN here (a screened step's, or 0): its sign tested on the bits.
    Scalar updateUnitUp(Scalar fieldAlongUp, Scalar magNorm, Scalar inverseCosDip2, Scalar dt, bool& disturbed);

    bool referenceValid() const { return referenceValid_; }
    Scalar normReference() const { return normReference_; }  // µT
    Scalar sinDipReference() const { return sinDipReference_; }

private:
    Scalar weigh(Scalar norm, Scalar sinDip, Scalar dt, bool& disturbed);
    // Both forms' last part: the factor (1 + d)², the flag, the reference moved by dn and dSinDip.
    // Inlined into both forms: the general one (AQUA-KF) then costs no call more than before.
    // `dtPositive`: Δt > 0, which the reference moves by (the caller's test: a comparison, or the
    // bits for a Δt it knows is not NaN).
    [[gnu::always_inline]] inline Scalar follow(Scalar d, Scalar dn, Scalar dSinDip, Scalar dt, bool dtPositive,
                                                bool& disturbed);
    // The first sample's norm and dip become the reference (returns false once there is one).
    [[gnu::always_inline]] inline bool adoptFirst(Scalar norm, Scalar sinDip);

    // Set by set() (the settings) and reset() (the reference), which both constructors call.
    Scalar inverseNormScaleSquared_;
    Scalar inverseDipScaleSquared_;
    bool enabled_;  // either scale set (from the parameters once, not compared per sample)
    Scalar inverseTimeConstant_;  // 1/τ_ref, 1/s
    Scalar normReference_;
    Scalar sinDipReference_;
    Scalar alphaDt_;             // the Δt alpha_ was computed for
    Scalar alpha_ = Scalar(0);   // 1 − exp(−Δt/τ_ref) (low_pass.hpp), formed before its first use (alphaDt_ is −1 until then)
    bool referenceValid_;
};

extern template class MagneticDisturbanceT<float>;
extern template class MagneticDisturbanceT<double>;

}  // namespace strapdown
