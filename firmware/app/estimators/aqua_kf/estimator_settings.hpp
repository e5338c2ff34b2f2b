// The estimator settings of this build: both filters', though it runs AQUA-KF only:
// the Mega's settings record and parameter list stay those of the boards with both (estimator_bank.hpp). Members of DeviceSettings
// and their parameters (estimator_parameters.hpp).
#pragma once

#include "app/estimator_parameters.hpp"
#include "core/aqua_kalman_filter.hpp"
#include "core/multiplicative_kalman_filter.hpp"

#define STRAPDOWN_ESTIMATOR_SETTINGS        \
    MultiplicativeKalmanFilterParameters mekf; \
    AquaKalmanFilterParameters aquaKf;
#define STRAPDOWN_ESTIMATOR_PARAMETERS(FLOAT, BOOL) STRAPDOWN_MEKF_PARAMETERS(FLOAT) STRAPDOWN_AQUA_KF_PARAMETERS(FLOAT, BOOL)
