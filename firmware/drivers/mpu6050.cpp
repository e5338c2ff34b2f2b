#include "drivers/mpu6050.hpp"

#include "drivers/invensense_scales.hpp"

namespace strapdown {
namespace {
// Register map (MPU-6000/6050 Register Map rev. 4.2).
constexpr uint8_t kSmplrtDiv = 0x19, kConfig = 0x1A, kGyroConfig = 0x1B, kAccelConfig = 0x1C;
constexpr uint8_t kIntEnable = 0x38, kIntStatus = 0x3A, kAccelXoutH = 0x3B, kPwrMgmt1 = 0x6B, kWhoAmI = 0x75;
constexpr uint8_t kSignalPathReset = 0x68, kUserCtrl = 0x6A;
constexpr uint8_t kResetGyroAccelTemp = 0x07, kI2cIfDis = 0x10;
constexpr uint8_t kDataReady = 0x01;
constexpr uint8_t kClockPllGyroX = 0x01, kDeviceReset = 0x80;

}  // namespace

// One loop of attempts for both kinds of transaction: a read of `length` registers from `reg` into
// `data`, or (`write`) the byte `*data` written to `reg` (on the AVR, two loops were 190 bytes).
[[gnu::noinline]] BusStatus Mpu6050::transfer(uint8_t reg, uint8_t* data, size_t length, bool write) {
    BusStatus status = BusStatus::Error;
    for (uint8_t attempt = 0; attempt < settings_.retries; ++attempt) {
        status = write ? bus_.write(settings_.address, reg, *data) : bus_.read(settings_.address, reg, data, length);
        if (status == BusStatus::Ok) return status;
        ++busErrors_;
    }
    return status;
}

BusStatus Mpu6050::readRegisters(uint8_t reg, uint8_t* data, size_t length) { return transfer(reg, data, length, false); }

BusStatus Mpu6050::writeRegister(uint8_t reg, uint8_t value) { return transfer(reg, &value, 1, true); }

InvensenseModel Mpu6050::begin() {
    uint8_t id = 0;
    if (readRegisters(kWhoAmI, &id, 1) != BusStatus::Ok) {
        model_ = InvensenseModel::None;
        healthy_ = false;
        return model_;
    }
    whoAmI_ = id;
    switch (id) {
        case 0x68: model_ = InvensenseModel::Mpu6050; break;
        case 0x70: model_ = InvensenseModel::Mpu6500; break;
        case 0x71: model_ = InvensenseModel::Mpu9250; break;
        case 0x73: model_ = InvensenseModel::Mpu9255; break;
        default: model_ = InvensenseModel::Unknown; break;  // a clone with another id: reported, not guessed
    }
    configured_ = model_ != InvensenseModel::Unknown && configure();
    healthy_ = configured_;
    return model_;
}

bool Mpu6050::configure() {
    consecutiveFailures_ = 0;  // the next attempt, if this one fails, after as many failures again
    if (writeRegister(kPwrMgmt1, kDeviceReset) != BusStatus::Ok) return false;
    bus_.delayMs(100);  // reset time
    if (settings_.spi) {
        // On SPI a device reset alone does not reset the signal paths (register map, PWR_MGMT_1
        // and SIGNAL_PATH_RESET notes); and USER_CTRL.I2C_IF_DIS, cleared by the reset, keeps the
        // MPU-6000's I²C slave from reading SPI traffic as I²C (register map, USER_CTRL).
        if (writeRegister(kSignalPathReset, kResetGyroAccelTemp) != BusStatus::Ok) return false;
        bus_.delayMs(100);
        if (writeRegister(kUserCtrl, kI2cIfDis) != BusStatus::Ok) return false;
    }
    const uint16_t rate = settings_.sampleRateHz < 4 ? 4 : (settings_.sampleRateHz > 1000 ? 1000 : settings_.sampleRateHz);
    // 1000 / rate (4 .. 250) by counting subtractions: once per configuration, and the 16-bit
    // division's libgcc routine was linked into the AVR's image for this line alone.
    uint8_t rateDivider = 0;
    for (uint16_t left = 1000; left >= rate; left = uint16_t(left - rate)) ++rateDivider;
    const bool ok = writeRegister(kPwrMgmt1, kClockPllGyroX) == BusStatus::Ok &&  // awake, PLL clock
                    writeRegister(kConfig, uint8_t(settings_.lowPass & 0x07)) == BusStatus::Ok &&
                    writeRegister(kSmplrtDiv, uint8_t(rateDivider - 1)) == BusStatus::Ok &&
                    writeRegister(kGyroConfig, uint8_t((settings_.gyroRange & 0x03) << 3)) == BusStatus::Ok &&
                    writeRegister(kAccelConfig, uint8_t((settings_.accelRange & 0x03) << 3)) == BusStatus::Ok &&
                    writeRegister(kIntEnable, kDataReady) == BusStatus::Ok;
    return ok;
}

void Mpu6050::reinitialise() {
    healthy_ = false;
    ++resets_;
    configured_ = configure();  // try to bring the device back; health says whether it worked
    healthy_ = configured_;
}

bool Mpu6050::read(RawImuSample& sample) {
    if (model_ == InvensenseModel::None || model_ == InvensenseModel::Unknown) return false;
    // Not configured_: a re-initialisation failed half-way: the part may be asleep, or sampling
    // with its reset ranges (not the ones the sensitivities say). No sample until one goes through;
    // it counts as a failed read (one failure path, one copy of reinitialise()).
    uint8_t status = 0;
    uint8_t burst[14];
    const bool ok = configured_ && readRegisters(kIntStatus, &status, 1) == BusStatus::Ok;
    if (ok && !(status & kDataReady)) return false;  // no new sample yet
    if (!ok || readRegisters(kAccelXoutH, burst, sizeof burst) != BusStatus::Ok) {
        if (++consecutiveFailures_ >= settings_.failuresBeforeReset) reinitialise();
        return false;
    }
    consecutiveFailures_ = 0;
    healthy_ = true;
    sample.timeUsec = clock_.microseconds();
    for (int i = 0; i < 3; ++i) {
        sample.accelerometer[i] = invensenseWord(burst + 2 * i);
        sample.gyroscope[i] = invensenseWord(burst + 8 + 2 * i);
        sample.magnetometer[i] = 0;
    }
    sample.hasMagnetometer = false;
    sample.temperature = invensenseTemperatureCelsius(model_, invensenseWord(burst + 6));  // TEMP_OUT_H/L
    sample.hasTemperature = true;
    return true;
}

float Mpu6050::accelerometerSensitivity() const { return invensenseAccelerometerSensitivity(settings_.accelRange); }

float Mpu6050::gyroscopeSensitivity() const { return invensenseGyroscopeSensitivity(settings_.gyroRange); }

}  // namespace strapdown
