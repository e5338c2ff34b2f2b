#include "drivers/ak8963.hpp"

namespace strapdown {
namespace {
constexpr uint8_t kWia = 0x00, kSt1 = 0x02, kHxl = 0x03, kCntl1 = 0x0A, kCntl2 = 0x0B, kAsax = 0x10;
constexpr uint8_t kExpectedWia = 0x48;
constexpr uint8_t kPowerDown = 0x00, kFuseRom = 0x0F, kContinuous2Bits16 = 0x16, kSoftReset = 0x01;
constexpr uint8_t kDataReady = 0x01, kOverflow = 0x08;
constexpr uint8_t kMpuIntPinCfg = 0x37, kMpuUserCtrl = 0x6A, kBypassEnable = 0x02;

int16_t clamp16(float v) {
    const float r = v >= 0.0f ? v + 0.5f : v - 0.5f;
    return int16_t(r > 32767.0f ? 32767.0f : (r < -32768.0f ? -32768.0f : r));
}
}  // namespace

bool Ak8963::begin() {
    present_ = false;
    // The MPU-9250 passes its auxiliary I²C bus through when its own master is off.
    if (bus_.write(mpuAddress_, kMpuUserCtrl, 0x00) != BusStatus::Ok ||
        bus_.write(mpuAddress_, kMpuIntPinCfg, kBypassEnable) != BusStatus::Ok)
        return false;
    if (bus_.read(kAddress, kWia, &whoAmI_, 1) != BusStatus::Ok || whoAmI_ != kExpectedWia) return false;
    uint8_t asa[3];
    const bool ok = bus_.write(kAddress, kCntl2, kSoftReset) == BusStatus::Ok &&
                    (bus_.delayMs(10), bus_.write(kAddress, kCntl1, kFuseRom) == BusStatus::Ok) &&
                    (bus_.delayMs(10), bus_.read(kAddress, kAsax, asa, 3) == BusStatus::Ok) &&
                    bus_.write(kAddress, kCntl1, kPowerDown) == BusStatus::Ok &&
                    (bus_.delayMs(10), bus_.write(kAddress, kCntl1, kContinuous2Bits16) == BusStatus::Ok);
    if (!ok) return false;
    for (int i = 0; i < 3; ++i) adjustment_[i] = (float(asa[i]) - 128.0f) / 256.0f + 1.0f;
    present_ = true;
    return true;
}

bool Ak8963::read(int16_t board[3]) {
    if (!present_) return false;
    uint8_t status = 0;
    if (bus_.read(kAddress, kSt1, &status, 1) != BusStatus::Ok || !(status & kDataReady)) return false;
    uint8_t data[7];  // HXL..HZH and ST2, which must be read to end the measurement
    if (bus_.read(kAddress, kHxl, data, sizeof data) != BusStatus::Ok) return false;
    if (data[6] & kOverflow) {  // magnetic sensor overflow: the value is meaningless
        ++overflows_;
        return false;
    }
    float m[3];
    for (int i = 0; i < 3; ++i) m[i] = float(int16_t(uint16_t(data[2 * i + 1]) << 8 | data[2 * i])) * adjustment_[i];
    board[0] = clamp16(m[1]);
    board[1] = clamp16(m[0]);
    board[2] = clamp16(-m[2]);
    return true;
}

}  // namespace strapdown
