// The MPU-9250 as one IMU against a fake of both parts: every inertial sample carries the
// latest field; without its magnetometer the board streams 6D and says so.
#include <doctest/doctest.h>

#include "fake_platform.hpp"  // FakeClock

#include <cstring>

#include "drivers/mpu9250.hpp"

using namespace strapdown;
using strapdown_test::FakeClock;

namespace {

class FakeMpu9250Bus : public RegisterBus {
public:
    uint8_t mpu[256] = {};
    uint8_t ak[256] = {};
    bool magnetometerFitted = true;
    bool dead = false;  // every transaction fails (a pulled wire)
    FakeMpu9250Bus() {
        mpu[0x75] = 0x71;
        ak[0x00] = 0x48;
        ak[0x10] = ak[0x11] = ak[0x12] = 128;  // ASA 1.0
    }
    BusStatus read(uint8_t device, uint8_t reg, uint8_t* data, size_t length) override {
        if (dead) return BusStatus::Nack;
        if (device == 0x68) {
            std::memcpy(data, mpu + reg, length);
            if (reg == 0x3A) mpu[0x3A] = 0;
            return BusStatus::Ok;
        }
        if (device != 0x0C || !magnetometerFitted || !(mpu[0x37] & 0x02)) return BusStatus::Nack;
        std::memcpy(data, ak + reg, length);
        if (reg <= 0x09 && reg + length > 0x09) ak[0x02] = 0;
        return BusStatus::Ok;
    }
    BusStatus write(uint8_t device, uint8_t reg, uint8_t value) override {
        if (dead) return BusStatus::Nack;
        if (device == 0x68) {
            if (reg == 0x6B && (value & 0x80)) {  // DEVICE_RESET: INT_PIN_CFG (bypass) back to 0 too
                std::memset(mpu, 0, sizeof mpu);
                mpu[0x75] = 0x71;
                mpu[0x6B] = 0x40;
                return BusStatus::Ok;
            }
            mpu[reg] = value;
            return BusStatus::Ok;
        }
        if (device != 0x0C || !magnetometerFitted || !(mpu[0x37] & 0x02)) return BusStatus::Nack;
        ak[reg] = value;
        return BusStatus::Ok;
    }
    void delayMs(uint32_t) override {}
    void inertialSample(int16_t az, int16_t temperature = 0) {
        std::memset(mpu + 0x3B, 0, 14);
        mpu[0x3F] = uint8_t(uint16_t(az) >> 8);
        mpu[0x40] = uint8_t(az & 0xFF);
        mpu[0x41] = uint8_t(uint16_t(temperature) >> 8);  // TEMP_OUT_H/L
        mpu[0x42] = uint8_t(temperature & 0xFF);
        mpu[0x3A] = 0x01;
    }
    void fieldSample(int16_t x, int16_t y, int16_t z) {
        const int16_t v[3] = {x, y, z};
        for (int i = 0; i < 3; ++i) {
            ak[0x03 + 2 * i] = uint8_t(v[i] & 0xFF);
            ak[0x04 + 2 * i] = uint8_t(uint16_t(v[i]) >> 8);
        }
        ak[0x09] = 0x10;
        ak[0x02] = 0x01;
    }
};

}  // namespace

TEST_CASE("MPU-9250: inertial samples carry the latest field, in board axes") {
    FakeClock clock;
    FakeMpu9250Bus bus;
    Mpu9250 imu(bus, clock);
    REQUIRE(imu.begin() == InvensenseModel::Mpu9250);
    REQUIRE(imu.magnetometerPresent());
    RawImuSample s{};
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK_FALSE(s.hasMagnetometer);  // no field measured yet
    bus.fieldSample(10, 20, 30);
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK(s.hasMagnetometer);
    CHECK(s.accelerometer[2] == 4096);
    CHECK(s.magnetometer[0] == 20);
    CHECK(s.magnetometer[1] == 10);
    CHECK(s.magnetometer[2] == -30);
    bus.inertialSample(4000, 3339);  // the field is held until its next sample (100 Hz vs 200 Hz)
    REQUIRE(imu.read(s));
    CHECK(s.magnetometer[0] == 20);
    // TEMP_OUT 3339 LSB: 3339/333.87 + 21 = 31.0 °C (MPU-9250 register map §4.23, offset 0 LSB).
    CHECK(s.hasTemperature);
    CHECK(s.temperature == doctest::Approx(31.001).epsilon(1e-4));
}

TEST_CASE("MPU-9250 without its magnetometer: 6D, and it says so") {
    FakeClock clock;
    FakeMpu9250Bus bus;
    bus.magnetometerFitted = false;
    Mpu9250 imu(bus, clock);
    CHECK(imu.begin() == InvensenseModel::Mpu9250);
    CHECK_FALSE(imu.magnetometerPresent());
    RawImuSample s{};
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK_FALSE(s.hasMagnetometer);
}

TEST_CASE("MPU-9250: after a re-initialisation (bypass off again) the AK8963 is set up again") {
    FakeClock clock;
    FakeMpu9250Bus bus;
    Mpu9250 imu(bus, clock);
    REQUIRE(imu.begin() == InvensenseModel::Mpu9250);
    RawImuSample s{};
    bus.fieldSample(10, 20, 30);
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    REQUIRE(s.hasMagnetometer);
    bus.dead = true;
    for (int i = 0; i < 5; ++i) CHECK_FALSE(imu.read(s));
    bus.dead = false;
    for (int i = 0; i < 5; ++i) CHECK_FALSE(imu.read(s));  // the inertial part re-initialised
    REQUIRE(imu.inertial().resets() == 2);
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK(imu.magnetometerPresent());
    CHECK(bus.mpu[0x37] == 0x02);  // bypass on again
    CHECK_FALSE(s.hasMagnetometer);  // no field since: the old one is not passed off as current
    bus.fieldSample(-1, -2, -3);
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK(s.hasMagnetometer);
    CHECK(s.magnetometer[0] == -2);
}

TEST_CASE("MPU-9250: a magnetometer that stops answering leaves no frozen field, and is set up again") {
    FakeClock clock;
    FakeMpu9250Bus bus;
    Mpu9250 imu(bus, clock);
    REQUIRE(imu.begin() == InvensenseModel::Mpu9250);
    RawImuSample s{};
    bus.fieldSample(10, 20, 30);
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    REQUIRE(s.hasMagnetometer);
    bus.magnetometerFitted = false;
    clock.now += 45000;  // held within five periods: still the current field
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK(s.hasMagnetometer);
    clock.now += 10000;  // 55 ms without a field: frozen, not current
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK_FALSE(s.hasMagnetometer);
    CHECK(s.accelerometer[2] == 4096);

    bus.magnetometerFitted = true;  // back, in power-down after a brown-out
    bus.ak[0x0A] = 0x00;
    for (int i = 0; i < Mpu9250::kSamplesBeforeMagnetometerRestart; ++i) {
        clock.now += 5000;
        bus.inertialSample(4096);
        REQUIRE(imu.read(s));
    }
    CHECK(bus.ak[0x0A] == 0x16);  // continuous mode 2 again
    bus.fieldSample(-5, -6, -7);
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK(s.hasMagnetometer);
    CHECK(s.magnetometer[0] == -6);
}

TEST_CASE("MPU-9250: the field's age is right across the wrap of the clock's low 32 bits (71.6 min)") {
    FakeClock clock;
    clock.now = (uint64_t(1) << 32) - 20000;  // the last field 20 ms before the wrap
    FakeMpu9250Bus bus;
    Mpu9250 imu(bus, clock);
    REQUIRE(imu.begin() == InvensenseModel::Mpu9250);
    RawImuSample s{};
    bus.fieldSample(10, 20, 30);
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    REQUIRE(s.hasMagnetometer);
    bus.magnetometerFitted = false;
    clock.now += 45000;  // 25 ms after the wrap: 45 ms old, still current
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK(s.hasMagnetometer);
    clock.now += 10000;  // 55 ms old: frozen, not current
    bus.inertialSample(4096);
    REQUIRE(imu.read(s));
    CHECK_FALSE(s.hasMagnetometer);
}
