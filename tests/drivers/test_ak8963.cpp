// The AK8963 driver against a register-level fake behind a fake MPU-9250's bypass.
#include <doctest/doctest.h>

#include <cstring>

#include "drivers/ak8963.hpp"

using namespace strapdown;

namespace {

class FakeAk8963Bus : public RegisterBus {
public:
    uint8_t mpu[256] = {};
    uint8_t ak[256] = {};
    bool magnetometerFitted = true;
    uint8_t mode = 0;

    FakeAk8963Bus() {
        ak[0x00] = 0x48;  // WIA
        ak[0x10] = 176;   // ASAX: (176 − 128)/256 + 1 = 1.1875
        ak[0x11] = 128;   // 1.0
        ak[0x12] = 64;    // 0.75
    }
    BusStatus read(uint8_t device, uint8_t reg, uint8_t* data, size_t length) override {
        if (device == 0x68) {
            std::memcpy(data, mpu + reg, length);
            return BusStatus::Ok;
        }
        // The magnetometer answers only through the bypass.
        if (device != Ak8963::kAddress || !magnetometerFitted || !(mpu[0x37] & 0x02)) return BusStatus::Nack;
        std::memcpy(data, ak + reg, length);
        if (reg <= 0x09 && reg + length > 0x09) ak[0x02] = 0;  // reading ST2 ends the measurement
        return BusStatus::Ok;
    }
    BusStatus write(uint8_t device, uint8_t reg, uint8_t value) override {
        if (device == 0x68) {
            mpu[reg] = value;
            return BusStatus::Ok;
        }
        if (device != Ak8963::kAddress || !magnetometerFitted || !(mpu[0x37] & 0x02)) return BusStatus::Nack;
        if (reg == 0x0A) mode = value;
        ak[reg] = value;
        return BusStatus::Ok;
    }
    void delayMs(uint32_t) override {}

    void sample(int16_t x, int16_t y, int16_t z, bool overflow = false) {
        const int16_t v[3] = {x, y, z};
        for (int i = 0; i < 3; ++i) {
            ak[0x03 + 2 * i] = uint8_t(v[i] & 0xFF);  // little-endian, unlike the MPU
            ak[0x04 + 2 * i] = uint8_t(uint16_t(v[i]) >> 8);
        }
        ak[0x09] = overflow ? 0x18 : 0x10;  // ST2: BITM (16-bit), HOFL on overflow
        ak[0x02] = 0x01;                     // ST1: DRDY
    }
};

}  // namespace

TEST_CASE("AK8963: found through the bypass, ASA read, 16-bit continuous mode 2") {
    FakeAk8963Bus bus;
    Ak8963 mag(bus);
    REQUIRE(mag.begin());
    CHECK(bus.mpu[0x37] == 0x02);  // bypass on
    CHECK(bus.mode == 0x16);       // continuous 2, 16-bit
    CHECK(mag.adjustment(0) == doctest::Approx(1.1875f));
    CHECK(mag.adjustment(2) == doctest::Approx(0.75f));
}

TEST_CASE("AK8963: sensitivity adjustment, axes remapped into the board frame, overflow discarded") {
    FakeAk8963Bus bus;
    Ak8963 mag(bus);
    REQUIRE(mag.begin());
    int16_t board[3];
    CHECK_FALSE(mag.read(board));  // no data ready
    bus.sample(100, -200, 400);
    REQUIRE(mag.read(board));
    CHECK(board[0] == -200);  // x_board = y_mag × 1.0
    CHECK(board[1] == 119);   // y_board = x_mag × 1.1875 = 118.75
    CHECK(board[2] == -300);  // z_board = −z_mag × 0.75
    CHECK_FALSE(mag.read(board));  // reading ST2 cleared DRDY
    bus.sample(32000, 0, 0, true);
    CHECK_FALSE(mag.read(board));
    CHECK(mag.overflows() == 1);
}

TEST_CASE("a MPU-9250 without its magnetometer (or a clone with another id) is reported, not guessed") {
    FakeAk8963Bus missing;
    missing.magnetometerFitted = false;
    Ak8963 none(missing);
    CHECK_FALSE(none.begin());
    CHECK_FALSE(none.present());
    FakeAk8963Bus clone;
    clone.ak[0x00] = 0x13;
    Ak8963 other(clone);
    CHECK_FALSE(other.begin());
    CHECK(other.whoAmI() == 0x13);
    int16_t board[3];
    CHECK_FALSE(other.read(board));
}

// The driver applies the ASA in integers (ak8963.cpp); the datasheet's formula in float, as the
// driver had it: H·((ASA − 128)/256 + 1), rounded half away from zero, clamped to 16 bits.
static int16_t adjustedAsInTheDatasheet(int16_t h, uint8_t asa) {
    const float v = float(h) * ((float(asa) - 128.0f) / 256.0f + 1.0f);
    const float r = v >= 0.0f ? v + 0.5f : v - 0.5f;
    return int16_t(r > 32767.0f ? 32767.0f : (r < -32768.0f ? -32768.0f : r));
}

TEST_CASE("AK8963: the integer sensitivity adjustment equals the float formula for every reading") {
    const uint8_t factoryValues[] = {0, 1, 64, 127, 128, 129, 176, 200, 254, 255};
    for (const uint8_t asa : factoryValues) {
        FakeAk8963Bus bus;
        bus.ak[0x10] = bus.ak[0x11] = bus.ak[0x12] = asa;
        Ak8963 mag(bus);
        REQUIRE(mag.begin());
        CHECK(mag.adjustment(1) == (float(asa) - 128.0f) / 256.0f + 1.0f);
        int mismatches = 0;
        for (int32_t h = -32768; h <= 32767; ++h) {
            bus.sample(int16_t(h), int16_t(h), int16_t(h));
            int16_t board[3];
            REQUIRE(mag.read(board));
            const int16_t expected = adjustedAsInTheDatasheet(int16_t(h), asa);
            // z_board = −z_mag: the float form rounded −(H·factor).
            const float v = -(float(h) * ((float(asa) - 128.0f) / 256.0f + 1.0f));
            const float r = v >= 0.0f ? v + 0.5f : v - 0.5f;
            const int16_t expectedZ = int16_t(r > 32767.0f ? 32767.0f : (r < -32768.0f ? -32768.0f : r));
            mismatches += (board[0] != expected) + (board[1] != expected) + (board[2] != expectedZ);
        }
        CHECK(mismatches == 0);
    }
}
