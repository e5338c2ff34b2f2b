#include <doctest/doctest.h>

#include <cstdint>
#include <random>

#include "protocol/telemetry_frames.hpp"

using namespace strapdown;

TEST_CASE("time_boot_ms by 16-bit long division equals the 64-bit division, modulo 2^32, for any time") {
    const uint64_t edges[] = {0,
                              999,
                              1000,
                              1001,
                              0xFFFFFFFFull,
                              0x100000000ull,
                              4294967295999ull,  // the last µs before time_boot_ms wraps
                              4294967296000ull,
                              4294967296001ull,
                              0xFFFFFFFFFFFFFFFFull,
                              0x8000000000000000ull};
    for (const uint64_t us : edges) CHECK(millisecondsOf(us) == uint32_t(us / 1000u));
    std::mt19937_64 random(14);
    for (int i = 0; i < 100000; ++i) {
        const uint64_t us = random() >> (random() % 64);  // every magnitude
        REQUIRE(millisecondsOf(us) == uint32_t(us / 1000u));
    }
}
