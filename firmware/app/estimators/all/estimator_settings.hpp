// The estimator settings of this build: both filters' (estimator_bank.hpp). Members of DeviceSettings
// and their parameters (estimator_parameters.hpp).
#pragma once

#include "app/estimator_parameters.hpp"
#include "core/aqua_kalman_filter.hpp"
#include "core/multiplicative_kalman_filter.hpp"

#define STRAPDOWN_ESTIMATOR_SETTINGS        \
    MultiplicativeKalmanFilterParameters mekf; \
    AquaKalmanFilterParameters aquaKf;
#define STRAPDOWN_ESTIMATOR_PARAMETERS(FLOAT, BOOL) STRAPDOWN_MEKF_PARAMETERS(FLOAT) STRAPDOWN_AQUA_KF_PARAMETERS(FLOAT, BOOL)
