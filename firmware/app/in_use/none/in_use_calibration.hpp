// Builds without the in-use calibrations (the 8-bit AVR: its 8 KB of RAM hold neither the
// collector, the learner, their settings nor their parameters; see ../full/in_use_calibration.hpp):
// eq. 4 with the static bias, no events, and the gyro temperature command refused as unsupported.
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/sample_counts.hpp"
#include "core/compensation.hpp"
#include "core/thermal_gyro_bias.hpp"
#include "ports/imu.hpp"

namespace strapdown {

struct InUseSettings {};

#define STRAPDOWN_IN_USE_PARAMETERS(FLOAT, BOOL)

class InUseCalibration {
public:
    enum Event : uint8_t { kNone = 0, kHardIronAccepted = 1u << 0, kThermalProgress = 1u << 1 };
    static constexpr bool kThermalCapture = false;

    static Vector3T<float> compensateGyroscope(const GyroscopeCalibration& gyroscope, const InUseSettings&,
                                               const RawImuSample& raw) {
        return strapdown::compensateGyroscope<float>(gyroscope, countsOf(raw.gyroscope));
    }
    uint8_t observe(const InUseSettings&, MagnetometerCalibration&, const RawImuSample&, const Vector3T<float>&,
                    const Vector3T<float>&, const Vector3T<float>&, float) {
        return kNone;
    }
    void startThermalCapture() {}
    ThermalFitResult finishThermalCapture(InUseSettings&) { return ThermalFitResult::TooFewPoints; }
    bool thermalCapturing() const { return false; }
    template <typename Append, typename AppendNumber>
    void describe(uint8_t, char* text, size_t, Append, AppendNumber) const {
        text[0] = '\0';
    }
};

}  // namespace strapdown
