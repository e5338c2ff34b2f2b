// InvenSense MPU-6050 / MPU-6500 family (and the accelerometer-gyroscope part of the MPU-9250)
// over a RegisterBus (MPU-6000/6050 Register Map and Descriptions, rev. 4.2), on I²C or, for the
// MPU-6000, on SPI (same registers; `spi` in the settings disables its I²C interface).
//
// Detection reads WHO_AM_I and names what answered (0x68 MPU-6050/6000, 0x70 MPU-6500,
// 0x71 MPU-9250, 0x73 MPU-9255); anything else is reported as unknown, never guessed. The driver
// wakes the device, sets ranges, digital low-pass and sample rate, enables data-ready, and reads
// accelerometer, temperature (°C, invensense_scales.hpp) and gyroscope in one 14-byte burst. A bus error is retried a bounded
// number of times; after repeated failures the device is marked unhealthy and re-initialised, and
// no sample is produced from a failed read (the estimator never sees garbage).
#pragma once

#include <cstdint>

#include "drivers/invensense_model.hpp"
#include "ports/clock.hpp"
#include "ports/imu.hpp"
#include "ports/register_bus.hpp"

namespace strapdown {

struct Mpu6050Settings {
    uint8_t address = 0x68;       // AD0 low; 0x69 with AD0 high
    uint8_t accelRange = 2;       // 0: ±2 g, 1: ±4 g, 2: ±8 g, 3: ±16 g
    uint8_t gyroRange = 2;        // 0: ±250, 1: ±500, 2: ±1000, 3: ±2000 °/s
    uint8_t lowPass = 3;          // DLPF_CFG: 3 = 44 Hz accelerometer, 42 Hz gyroscope
    uint16_t sampleRateHz = 200;  // 1 kHz internal rate / (1 + SMPLRT_DIV)
    bool spi = false;             // an MPU-6000 on SPI (spi_register_bus.hpp): primary I²C interface disabled
    uint8_t retries = 3;          // attempts per transaction
    uint8_t failuresBeforeReset = 5;  // consecutive failed samples before re-initialisation
};

class Mpu6050 : public Imu {
public:
    // constexpr: a driver that is a global (the AVR board's) is initialised with the static data,
    // not by stores of each member at boot.
    constexpr Mpu6050(RegisterBus& bus, const Clock& clock, const Mpu6050Settings& settings = Mpu6050Settings())
        : bus_(bus), clock_(clock), settings_(settings) {}
    // The output rate configure() sets (Mpu6050Settings::sampleRateHz), for a board that learns it
    // after construction (the AVR's, from its stored settings): before begin().
    void setSampleRateHz(uint16_t hz) { settings_.sampleRateHz = hz; }

    // Detects and configures; returns the model found (None: nothing answered).
    InvensenseModel begin();
    InvensenseModel model() const { return model_; }
    uint8_t whoAmI() const { return whoAmI_; }

    bool read(RawImuSample& sample) override;  // a new sample on data-ready, raw counts, board axes
    bool healthy() const override { return healthy_; }
    uint32_t busErrors() const { return busErrors_; }
    uint32_t resets() const { return resets_; }

    float accelerometerSensitivity() const;  // (m/s²)/LSB for the configured range
    float gyroscopeSensitivity() const;      // (rad/s)/LSB for the configured range

private:
    BusStatus transfer(uint8_t reg, uint8_t* data, size_t length, bool write);
    BusStatus readRegisters(uint8_t reg, uint8_t* data, size_t length);
    BusStatus writeRegister(uint8_t reg, uint8_t value);
    bool configure();
    void reinitialise();

    RegisterBus& bus_;
    const Clock& clock_;
    Mpu6050Settings settings_;
    InvensenseModel model_ = InvensenseModel::None;
    uint8_t whoAmI_ = 0;
    bool healthy_ = false;
    bool configured_ = false;  // the last (re-)initialisation went through
    uint32_t busErrors_ = 0;
    uint32_t resets_ = 0;
    uint8_t consecutiveFailures_ = 0;
};

}  // namespace strapdown
