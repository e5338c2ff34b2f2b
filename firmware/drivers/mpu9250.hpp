// The MPU-9250 as one IMU: its accelerometer and gyroscope (mpu6050.hpp, same registers) and its
// AK8963 magnetometer (ak8963.hpp), every sample carrying the latest field in board axes.
#pragma once

#include "drivers/ak8963.hpp"
#include "drivers/mpu6050.hpp"

namespace strapdown {

class Mpu9250 : public Imu {
public:
    static constexpr uint32_t kFieldStaleUs = 50000;  // five periods of the AK8963's 100 Hz
    static constexpr uint16_t kSamplesBeforeMagnetometerRestart = 1000;  // ≈ 5 s at 200 Hz

    // constexpr, as its parts' (mpu6050.hpp): the AVR board's global one is static data.
    constexpr Mpu9250(RegisterBus& bus, const Clock& clock, const Mpu6050Settings& settings = Mpu6050Settings())
        : inertial_(bus, clock, settings), magnetometer_(bus, settings.address) {}
    void setSampleRateHz(uint16_t hz) { inertial_.setSampleRateHz(hz); }  // before begin()

    // The model found; `magnetometerPresent()` says whether the AK8963 answered (a 9250 without
    // it, or a 6500 sold as a 9250, then streams 6D, reported rather than guessed).
    InvensenseModel begin() {
        const InvensenseModel model = inertial_.begin();
        magnetometerPresent_ = inertial_.healthy() && magnetometer_.begin();
        inertialResets_ = uint8_t(inertial_.resets());
        return model;
    }
    bool magnetometerPresent() const { return magnetometerPresent_; }
    const Mpu6050& inertial() const { return inertial_; }
    const Ak8963& magnetometer() const { return magnetometer_; }

    bool read(RawImuSample& sample) override {
        if (!inertial_.read(sample)) return false;
        if (uint8_t(inertial_.resets()) != inertialResets_) {
            // The re-initialisation reset the MPU, bypass included: the AK8963 is out of reach
            // until it is set up again, and the field held from before is no longer current.
            inertialResets_ = uint8_t(inertial_.resets());
            magnetometerPresent_ = magnetometer_.begin();
            haveField_ = false;
        }
        // Ak8963::read writes the field only when it returns true: straight into the one held.
        if (magnetometerPresent_ && magnetometer_.read(lastField_)) {
            haveField_ = true;
            lastFieldUs_ = uint32_t(sample.timeUsec);
            samplesWithoutField_ = 0;
        } else if (magnetometerPresent_) {
            // A magnetometer that stopped answering leaves a frozen field: after a few of its
            // periods it is no longer current (6D); after a long silence it is set up again.
            if (haveField_ && uint32_t(sample.timeUsec) - lastFieldUs_ > kFieldStaleUs) haveField_ = false;
            if (++samplesWithoutField_ >= kSamplesBeforeMagnetometerRestart) {
                samplesWithoutField_ = 0;
                magnetometer_.begin();
            }
        }
        for (int i = 0; i < 3; ++i) sample.magnetometer[i] = lastField_[i];
        sample.hasMagnetometer = haveField_;  // the 100 Hz field, held between its samples
        return true;
    }
    bool healthy() const override { return inertial_.healthy(); }

private:
    Mpu6050 inertial_;
    Ak8963 magnetometer_;
    int16_t lastField_[3] = {0, 0, 0};
    bool haveField_ = false;
    bool magnetometerPresent_ = false;
    // The low 32 bits of the last field's time, compared by difference: exact across their wrap
    // (every 71.6 minutes), and no 64-bit arithmetic on an AVR.
    uint32_t lastFieldUs_ = 0;
    uint16_t samplesWithoutField_ = 0;
    // The low byte of the MPU's re-initialisations already followed by the AK8963's: enough to see
    // a new one, since inertial_.read() makes at most one per call and each call is followed here.
    uint8_t inertialResets_ = 0;
};

}  // namespace strapdown
