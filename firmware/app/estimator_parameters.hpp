// The estimators' parameters (MAVLink names, DeviceSettings members, ranges), one list per filter,
// written once: the build's estimator_settings.hpp (firmware/app/estimators/<choice>/) puts those of
// the filters it keeps settings for into the parameter table (parameter_table.cpp), expanded with
// the table's own macros.
#pragma once

// MEKF (multiplicative_kalman_filter.hpp): units as there.
#define STRAPDOWN_MEKF_PARAMETERS(FLOAT) \
    FLOAT("MEKF_GYR_NOISE", mekf.gyroscopeNoise, 1e-5f, 1.0f), \
    FLOAT("MEKF_BIAS_RW", mekf.biasRandomWalk, 0.0f, 0.01f), \
    FLOAT("MEKF_BIAS_INIT", mekf.initialBiasSigma, 0.0f, 0.5f), \
    FLOAT("MEKF_ACC_NOISE", mekf.accelerometerNoise, 1e-4f, 50.0f), \
    FLOAT("MEKF_ACC_TAU", mekf.accelerometerTimeConstant, 0.0f, 60.0f), \
    FLOAT("MEKF_ACC_DEV", mekf.accelerationDeviationScale, 0.0f, 100.0f), \
    FLOAT("MEKF_BIAS_ACCTH", mekf.motionBiasAccelerationThreshold, -1.0f, 100.0f), \
    FLOAT("MEKF_MAG_NOISE", mekf.magnetometerNoise, 1e-3f, 100.0f), \
    FLOAT("MEKF_MAG_NORM", mekf.magneticNormDeviationScale, 0.0f, 100.0f), \
    FLOAT("MEKF_MAG_DIP", mekf.magneticDipDeviationScale, 0.0f, 3.2f), \
    FLOAT("MEKF_MAG_TAU", mekf.magneticReferenceTimeConstant, 0.1f, 3600.0f), \
    FLOAT("MEKF_REST_GYR", mekf.restGyroscopeThreshold, 1e-4f, 1.0f), \
    FLOAT("MEKF_REST_ACC", mekf.restAccelerometerThreshold, 1e-3f, 10.0f), \
    FLOAT("MEKF_REST_TIME", mekf.restMinimumTime, 0.1f, 60.0f),

// AQUA-KF (aqua_kalman_filter.hpp).
#define STRAPDOWN_AQUA_KF_PARAMETERS(FLOAT, BOOL) \
    FLOAT("AKF_GYR_NOISE", aquaKf.gyroscopeNoise, 1e-5f, 1.0f), \
    FLOAT("AKF_ACC_NOISE", aquaKf.accelerometerNoise, 1e-4f, 50.0f), \
    FLOAT("AKF_MAG_NOISE", aquaKf.magnetometerNoise, 1e-3f, 100.0f), \
    FLOAT("AKF_ACC_DEV", aquaKf.accelerationDeviationScale, 0.0f, 100.0f), \
    FLOAT("AKF_ACC_TAU", aquaKf.accelerometerTimeConstant, 0.0f, 60.0f), \
    BOOL("AKF_LEVEL_PRED", aquaKf.levelFieldWithPrediction), \
    BOOL("AKF_REST_BIAS", aquaKf.restBiasEstimation),
