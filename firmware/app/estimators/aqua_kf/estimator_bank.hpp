// The estimators this build carries: AQUA-KF only. For the ATmega2560 (Arduino Mega), where both
// filters do not fit beside the application: the MEKF object is another 467 bytes of its 8 KB of
// RAM, which the stack needs (measured, README "Arduino AVR"). Selecting the MEKF (SD_ESTIMATOR 0)
// is refused with a STATUSTEXT; stored settings that ask for it run AQUA-KF.
#pragma once

#include <cstdint>

#include "app/device_settings.hpp"
#include "core/aqua_kalman_filter.hpp"

namespace strapdown {

class EstimatorBank {
public:
    // AQUA-KF's reset() reads its initial covariance from its parameters: built with the defaults,
    // as before, and set by applySettings() at once (the MEKF's banks take the settings' here).
    explicit EstimatorBank(const DeviceSettings&) {}
    static bool supports(uint8_t kind) { return kind == uint8_t(EstimatorKind::AquaKalmanFilter); }
    static uint8_t resolve(uint8_t) { return uint8_t(EstimatorKind::AquaKalmanFilter); }

    void setParameters(const DeviceSettings& settings) { aquaKf_.setParameters(settings.aquaKf); }
    void reset() { aquaKf_.reset(); }
    uint16_t update(uint8_t, const Vector3T<float>& gyr, const Vector3T<float>& acc, const Vector3T<float>* mag,
                    float dt, Vector4T<float>& q, Vector3T<float>& bias) {
        const uint16_t flags = mag ? aquaKf_.update(gyr, acc, *mag, dt) : aquaKf_.update(gyr, acc, dt);
        q = aquaKf_.quaternion();
        bias = aquaKf_.gyroscopeBias();
        return flags;
    }

private:
    AquaKalmanFilter aquaKf_;
};

}  // namespace strapdown
