// The estimators this build carries: the MEKF only. For the ATmega328P (Arduino Uno, Nano), whose
// 32 KB of flash and 2 KB of RAM hold one filter beside the application: the MEKF, cheaper per
// update than AQUA-KF (230 k against 420 k cycles on the AVR, README "Arduino AVR") and the more
// accurate on BROAD. Selecting AQUA-KF (SD_ESTIMATOR 1) is refused with a STATUSTEXT; stored
// settings that ask for it run the MEKF.
#pragma once

#include <cstdint>

#include "app/device_settings.hpp"
#include "core/multiplicative_kalman_filter.hpp"

namespace strapdown {

class EstimatorBank {
public:
    // Built with the settings' parameters, which applySettings() sets again at once (the MEKF's
    // constructor is setParameters() then reset(), and its reset() reads no parameter: the same
    // state as built with the defaults and then set), not with a default parameter set made for it
    // (on the ATmega328P a call of its 442-byte constructor and a temporary on the boot's stack).
    explicit EstimatorBank(const DeviceSettings& settings) : mekf_(settings.mekf) {}
    static bool supports(uint8_t kind) { return kind == uint8_t(EstimatorKind::Mekf); }
    static uint8_t resolve(uint8_t) { return uint8_t(EstimatorKind::Mekf); }

    void setParameters(const DeviceSettings& settings) { mekf_.setParameters(settings.mekf); }
    void reset() { mekf_.reset(); }
    uint16_t update(uint8_t, const Vector3T<float>& gyr, const Vector3T<float>& acc, const Vector3T<float>* mag,
                    float dt, Vector4T<float>& q, Vector3T<float>& bias) {
        const uint16_t flags = mag ? mekf_.update(gyr, acc, *mag, dt) : mekf_.update(gyr, acc, dt);
        q = mekf_.quaternion();
        bias = mekf_.gyroscopeBias();
        return flags;
    }

private:
    MultiplicativeKalmanFilter mekf_;
};

}  // namespace strapdown
