// AsahiKASEI AK8963 magnetometer inside the MPU-9250, reached through the MPU's I²C bypass
// (AK8963 datasheet; MPU-9250 Register Map rev. 1.6). 16-bit output (0.15 µT/LSB) in continuous
// mode 2 (100 Hz); each axis corrected with its factory sensitivity adjustment (fuse ROM ASA:
// H·((ASA − 128)/256 + 1)); overflowed samples (HOFL) discarded; axes remapped into the board
// frame of the MPU's accelerometer and gyroscope (x_board = y_mag, y_board = x_mag, z_board = −z_mag).
#pragma once

#include <cstddef>
#include <cstdint>

#include "ports/register_bus.hpp"

namespace strapdown {

class Ak8963 {
public:
    static constexpr uint8_t kAddress = 0x0C;
    static constexpr float kSensitivity = 0.15f;  // µT/LSB, 16-bit mode

    constexpr Ak8963(RegisterBus& bus, uint8_t mpuAddress = 0x68) : bus_(bus), mpuAddress_(mpuAddress) {}

    // Opens the MPU's bypass, checks WIA, resets, reads the ASA, starts 100 Hz. False: not found
    // (a MPU-9250 without its magnetometer, or a clone): reported by the caller, not guessed.
    bool begin();
    bool present() const { return present_; }
    uint8_t whoAmI() const { return whoAmI_; }
    // The ASA factor of `axis` (0 x, 1 y, 2 z, magnetometer axes): (ASA − 128)/256 + 1.
    float adjustment(int axis) const { return float(asa_[axis] + 128) / 256.0f; }

    // A new, valid sample in board axes (raw counts after the ASA correction); false otherwise, with
    // `board` untouched (Mpu9250 reads into the field it holds).
    bool read(int16_t board[3]);
    uint32_t overflows() const { return overflows_; }

private:
    bool write(uint8_t device, uint8_t reg, uint8_t value, uint8_t delayAfterMs);
    bool readRegisters(uint8_t reg, uint8_t* data, size_t length);

    RegisterBus& bus_;
    uint8_t mpuAddress_;
    bool present_ = false;
    uint8_t whoAmI_ = 0;
    // The fuse ROM's ASA bytes as read, 128 (a factor of 1) until then: 3 bytes instead of three
    // floats, whose initial image avr-gcc kept in the AVR's RAM (.data). read() applies them in
    // integers, exactly as the float form (ak8963.cpp).
    uint8_t asa_[3] = {128, 128, 128};
    uint32_t overflows_ = 0;
};

}  // namespace strapdown
