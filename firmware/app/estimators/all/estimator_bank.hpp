// The estimators this build carries: both, the MEKF and AQUA-KF (every board with the RAM for
// them, the virtual board, the tests). The build selects this directory or another one of
// firmware/app/estimators/ on its include path: one small class per choice, no #ifdef in the
// application (see firmware/app/estimators/aqua_kf/ for the 8-bit AVR boards).
#pragma once

#include <cstdint>

#include "app/device_settings.hpp"
#include "core/aqua_kalman_filter.hpp"
#include "core/multiplicative_kalman_filter.hpp"

namespace strapdown {

class EstimatorBank {
public:
    // Built with the settings' parameters, which applySettings() sets again at once (the MEKF's
    // constructor is setParameters() then reset(), and its reset() reads no parameter: the same
    // state as built with the defaults and then set), not with a default parameter set made for it
    // (on the ATmega328P a call of its 442-byte constructor and a temporary on the boot's stack).
    // AQUA-KF's reset() reads its initial covariance from its parameters: built with the defaults,
    // as before, and set by applySettings().
    explicit EstimatorBank(const DeviceSettings& settings) : mekf_(settings.mekf) {}
    static bool supports(uint8_t kind) {
        return kind == uint8_t(EstimatorKind::Mekf) || kind == uint8_t(EstimatorKind::AquaKalmanFilter);
    }
    // The estimator that runs for a requested kind (the requested one, when this build has it).
    static uint8_t resolve(uint8_t kind) { return supports(kind) ? kind : uint8_t(EstimatorKind::Mekf); }

    void setParameters(const DeviceSettings& settings) {
        mekf_.setParameters(settings.mekf);
        aquaKf_.setParameters(settings.aquaKf);
    }
    void reset() {
        mekf_.reset();
        aquaKf_.reset();
    }
    // One step of the estimator `kind` (resolved); `mag` null: 6D. Returns its flags.
    uint16_t update(uint8_t kind, const Vector3T<float>& gyr, const Vector3T<float>& acc, const Vector3T<float>* mag,
                    float dt, Vector4T<float>& q, Vector3T<float>& bias) {
        uint16_t flags;
        if (resolve(kind) == uint8_t(EstimatorKind::Mekf)) {
            flags = mag ? mekf_.update(gyr, acc, *mag, dt) : mekf_.update(gyr, acc, dt);
            q = mekf_.quaternion();
            bias = mekf_.gyroscopeBias();
        } else {
            flags = mag ? aquaKf_.update(gyr, acc, *mag, dt) : aquaKf_.update(gyr, acc, dt);
            q = aquaKf_.quaternion();
            bias = aquaKf_.gyroscopeBias();
        }
        return flags;
    }

private:
    MultiplicativeKalmanFilter mekf_;
    AquaKalmanFilter aquaKf_;
};

}  // namespace strapdown
