// What the estimators share around their filters: screening a step's samples (with the flags
// that say why one was refused) and deriving the settings of the shared detectors. Templates on
// the estimator's parameter struct, which names the same limits in every estimator.
#pragma once

#include <cstdint>

#include "core/estimator_flags.hpp"
#include "core/magnetic_disturbance.hpp"
#include "core/rest_bias_estimator.hpp"
#include "core/sample_checks.hpp"

namespace strapdown {

// 1/s² of the acceleration deviation scale that soft-weights the tilt correction (0 turns the
// weighting off), as both filters derive it from their parameters.
template <typename Parameters, typename S>
S inverseDeviationScaleSquared(const Parameters& p) {
    return inverseSquareOrZero<S>(p.accelerationDeviationScale);
}

// Screens the accelerometer and magnetometer of one step: sets `accOk`, adds the flags and returns
// the magnetometer to use (nullptr when absent or refused). `acc2` and `mag2` receive |a|² and
// |m|² of the samples accepted, for a filter that uses them too.
template <typename S>
const Vector3T<S>* screenFieldSamples(const SampleLimitsT<S>& limits, const Vector3T<S>& acc, const Vector3T<S>* mag,
                                      bool& accOk, uint16_t& flags, S& acc2, S& mag2) {
    accOk = squaredNormWithin<S>(acc, limits.minimumAcceleration2, limits.maximumAcceleration2, acc2);
    if (!accOk) flags |= kFlagAccelerometerRejected;
    if (mag == nullptr) {
        flags |= kFlagMagnetometerAbsent;
        return nullptr;
    }
    if (!squaredNormWithin<S>(*mag, limits.minimumMagneticField2, limits.maximumMagneticField2, mag2)) {
        flags |= kFlagMagnetometerRejected;
        return nullptr;
    }
    return mag;
}

template <typename S>
const Vector3T<S>* screenFieldSamples(const SampleLimitsT<S>& limits, const Vector3T<S>& acc, const Vector3T<S>* mag,
                                      bool& accOk, uint16_t& flags) {
    S acc2, mag2;
    return screenFieldSamples<S>(limits, acc, mag, accOk, flags, acc2, mag2);
}

// Screens the gyroscope and the time step of one step; returns whether a prediction may run.
template <typename S> bool screenMotionSamples(const SampleLimitsT<S>& limits, const Vector3T<S>& gyr, S dt, uint16_t& flags) {
    const bool dtOk = timeStepValid<S>(dt, limits.maximumTimeStep);
    const bool gyrOk = squaredNormAtMost<S>(gyr, limits.maximumAngularRate2);
    if (!dtOk) flags |= kFlagTimeStepRejected;
    if (!gyrOk) flags |= kFlagGyroscopeRejected;
    return dtOk && gyrOk;
}

// Built by aggregate initialisation, every field from a value (in the declaration order of the
// structs), not default-initialised and then overwritten: avr-gcc copies a default-initialised
// struct from a RAM (.data) image of its defaults (24 + 12 B of the ATmega328P's RAM).
template <typename Parameters> RestDetectionParameters restDetectionParameters(const Parameters& p) {
    return RestDetectionParameters{p.restGyroscopeThreshold, p.restAccelerometerThreshold, p.restMinimumTime,
                                   RestDetectionParameters{}.filterTimeConstant, p.maximumGyroscopeBias, p.gravity};
}

template <typename Parameters> MagneticDisturbanceParameters magneticDisturbanceParameters(const Parameters& p) {
    return MagneticDisturbanceParameters{p.magneticNormDeviationScale, p.magneticDipDeviationScale,
                                         p.magneticReferenceTimeConstant};
}

}  // namespace strapdown
