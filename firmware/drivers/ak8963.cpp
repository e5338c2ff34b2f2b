#include "drivers/ak8963.hpp"

namespace strapdown {
namespace {
constexpr uint8_t kWia = 0x00, kSt1 = 0x02, kHxl = 0x03, kCntl1 = 0x0A, kCntl2 = 0x0B, kAsax = 0x10;
constexpr uint8_t kExpectedWia = 0x48;
constexpr uint8_t kPowerDown = 0x00, kFuseRom = 0x0F, kContinuous2Bits16 = 0x16, kSoftReset = 0x01;
constexpr uint8_t kDataReady = 0x01, kOverflow = 0x08;
constexpr uint8_t kMpuIntPinCfg = 0x37, kMpuUserCtrl = 0x6A, kBypassEnable = 0x02;

// The adjusted value ±H·((ASA − 128)/256 + 1) = ±H·(ASA + 128)/256 (− when `negate`: the board's
// z is −z_mag), rounded half away from zero and clamped to 16 bits: from the exact product of the
// magnitudes |H|·(ASA + 128) (|H| ≤ 2¹⁵, ASA + 128 ≤ 383: below 2²⁴), plus 128, over 256, with the
// sign put back. In float, H times the factor is that product over 256, exact, and so is ±0.5 on
// it: the float form (the datasheet's formula, tests/drivers/test_ak8963.cpp) gives the same
// integer, without the AVR's float multiplications and rounding code.
int16_t adjusted(int16_t raw, uint8_t asa, bool negate) {
    const bool negative = (raw < 0) != negate;
    const uint16_t magnitude = raw < 0 ? uint16_t(-int32_t(raw)) : uint16_t(raw);
    // At most (2^15 * 383 + 128) / 256 < 2^16: 16 bits from here on (on the AVR, 32-bit compares).
    uint16_t rounded = uint16_t((uint32_t(magnitude) * uint16_t(asa + 128u) + 128u) >> 8);
    const uint16_t limit = negative ? 32768u : 32767u;
    if (rounded > limit) rounded = limit;
    return int16_t(negative ? uint16_t(0u - rounded) : rounded);
}
}  // namespace

// A register write, then `delayAfterMs` if it went through: out of line, so that each step of
// begin() is one call with constants, not the bus's virtual call (AVR: 170 bytes less).
bool Ak8963::write(uint8_t device, uint8_t reg, uint8_t value, uint8_t delayAfterMs) {
    if (bus_.write(device, reg, value) != BusStatus::Ok) return false;
    if (delayAfterMs) bus_.delayMs(delayAfterMs);
    return true;
}

// A read of the magnetometer's registers: out of line, one virtual call for its four uses.
[[gnu::noinline]] bool Ak8963::readRegisters(uint8_t reg, uint8_t* data, size_t length) {
    return bus_.read(kAddress, reg, data, length) == BusStatus::Ok;
}

bool Ak8963::begin() {
    present_ = false;
    // The MPU-9250 passes its auxiliary I²C bus through when its own master is off.
    if (!write(mpuAddress_, kMpuUserCtrl, 0x00, 0) || !write(mpuAddress_, kMpuIntPinCfg, kBypassEnable, 0)) return false;
    if (!readRegisters(kWia, &whoAmI_, 1) || whoAmI_ != kExpectedWia) return false;
    // The fuse ROM's adjustments straight into asa_ (the part's own values even if a later step
    // fails: they do not change; present_ says whether the magnetometer is in use).
    present_ = write(kAddress, kCntl2, kSoftReset, 10) && write(kAddress, kCntl1, kFuseRom, 10) &&
               readRegisters(kAsax, asa_, 3) && write(kAddress, kCntl1, kPowerDown, 10) &&
               write(kAddress, kCntl1, kContinuous2Bits16, 0);
    return present_;
}

bool Ak8963::read(int16_t board[3]) {
    if (!present_) return false;
    uint8_t status = 0;
    if (!readRegisters(kSt1, &status, 1) || !(status & kDataReady)) return false;
    uint8_t data[7];  // HXL..HZH and ST2, which must be read to end the measurement
    if (!readRegisters(kHxl, data, sizeof data)) return false;
    if (data[6] & kOverflow) {  // magnetic sensor overflow: the value is meaningless
        ++overflows_;
        return false;
    }
    // Board axes from the magnetometer's: x_board = y_mag, y_board = x_mag, z_board = −z_mag.
    // By the magnetometer's axis (its bytes in order): x_mag to board 1, y_mag to board 0, z_mag to 2.
    for (uint8_t axis = 0; axis < 3; ++axis) {
        const bool z = axis == 2;
        board[z ? 2 : axis ^ 1] = adjusted(int16_t(uint16_t(data[2 * axis + 1]) << 8 | data[2 * axis]), asa_[axis], z);
    }
    return true;
}

}  // namespace strapdown
