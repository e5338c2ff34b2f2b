// Register-free fakes of the platform interfaces for the application tests: an IMU that is level
// and still, a link that is two byte queues, a clock the test sets, storage in an array.
#pragma once

#include <cstring>
#include <vector>

#include "ports/clock.hpp"
#include "ports/imu.hpp"
#include "ports/link.hpp"
#include "ports/storage.hpp"

namespace strapdown_test {

using namespace strapdown;

class FakeClock : public Clock {
public:
    uint64_t now = 0;
    uint64_t microseconds() const override { return now; }
};

class StillImu : public Imu {
public:
    explicit StillImu(const FakeClock& clock) : clock_(clock) {}
    uint64_t periodUs = 5000;
    uint64_t next = 5000;
    int16_t turnRate = 0;  // gyroscope z counts added (a turn the accelerometer does not see)
    bool answering = true;  // false: the sensor does not answer (no samples, unhealthy)
    bool read(RawImuSample& s) override {
        if (!answering || clock_.now < next) return false;
        s = {};
        s.timeUsec = next;
        s.accelerometer[2] = 4096;  // 1 g at 4096 LSB/g
        s.gyroscope[0] = 3;
        s.gyroscope[2] = int16_t(turnRate + (turnRate ? (int(next / periodUs) % 7) * 40 : 0));  // unsteady
        s.magnetometer[0] = 133;  // 20 µT north along the board's x (x points north) at 0.15 µT/LSB
        s.magnetometer[2] = -300;  // 45 µT down
        s.hasMagnetometer = true;
        next += periodUs;
        return true;
    }
    bool healthy() const override { return answering; }

private:
    const FakeClock& clock_;
};

class QueueLink : public Link {
public:
    std::vector<uint8_t> sent;      // what the device wrote
    std::vector<uint8_t> incoming;  // what the host "sent", consumed by read()
    size_t write(const uint8_t* data, size_t length) override {
        sent.insert(sent.end(), data, data + length);
        return length;
    }
    size_t read(uint8_t* buffer, size_t capacity) override {
        const size_t n = incoming.size() < capacity ? incoming.size() : capacity;
        std::memcpy(buffer, incoming.data(), n);
        incoming.erase(incoming.begin(), incoming.begin() + long(n));
        return n;
    }
};

class ArrayStorage : public Storage {
public:
    uint8_t bytes[2048];
    ArrayStorage() { std::memset(bytes, 0xFF, sizeof bytes); }
    size_t capacity() const override { return sizeof bytes; }
    bool read(size_t offset, uint8_t* data, size_t length) override {
        if (offset + length > sizeof bytes) return false;
        std::memcpy(data, bytes + offset, length);
        return true;
    }
    bool write(size_t offset, const uint8_t* data, size_t length) override {
        if (offset + length > sizeof bytes) return false;
        std::memcpy(bytes + offset, data, length);
        return true;
    }
};

}  // namespace strapdown_test
