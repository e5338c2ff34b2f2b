// The estimator settings of this build: the MEKF's only, the one filter it carries (the
// ATmega328P: AQUA-KF's 86 bytes of settings are RAM it does not have, and its parameters would
// set nothing). Members of DeviceSettings and their parameters (estimator_parameters.hpp).
#pragma once

#include "app/estimator_parameters.hpp"
#include "core/multiplicative_kalman_filter.hpp"

#define STRAPDOWN_ESTIMATOR_SETTINGS MultiplicativeKalmanFilterParameters mekf;
#define STRAPDOWN_ESTIMATOR_PARAMETERS(FLOAT, BOOL) STRAPDOWN_MEKF_PARAMETERS(FLOAT)
