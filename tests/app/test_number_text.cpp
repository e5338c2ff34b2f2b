#include <doctest/doctest.h>

#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

#include "app/number_text.hpp"

using namespace strapdown;

namespace {
std::string formatted(float value, size_t capacity = 24) {
    char out[24];
    const size_t n = formatNumber(out, capacity, value);
    CHECK(n == std::strlen(out));
    return out;
}
}  // namespace

TEST_CASE("numbers are written with up to six decimals, trailing zeros dropped") {
    CHECK(formatted(0.0f) == "0");
    CHECK(formatted(12.5f) == "12.5");
    CHECK(formatted(-0.25f) == "-0.25");
    CHECK(formatted(1e7f) == "10000000");
    CHECK(formatted(0.000123f) == "0.000123");
    CHECK(formatted(0.9999999f) == "1");  // the rounded fraction carries into the whole part
    CHECK(formatted(-3e9f) == "-huge");
}

TEST_CASE("a number or a word is cut at the buffer's capacity") {
    CHECK(formatted(123456.0f, 4) == "123");
    char text[8] = "ab";
    appendText(text, sizeof text, "cdefghij");
    CHECK(std::string(text) == "abcdefg");
    char number[8] = "x=";
    appendNumber(number, sizeof number, 3.75f);
    CHECK(std::string(number) == "x=3.75");
}

namespace {
// The formatter as it was before it wrote backwards (two digit buffers reversed): the reference
// the one in number_text.cpp must equal, text for text.
std::string formattedForwards(float value) {
    char buffer[24];
    size_t n = 0;
    if (value < 0) {
        buffer[n++] = '-';
        value = -value;
    }
    if (!(value < 1e9f)) {
        const char* big = "huge";
        while (*big) buffer[n++] = *big++;
    } else {
        uint32_t whole = uint32_t(value);
        uint32_t fraction = uint32_t((value - float(whole)) * 1e6f + 0.5f);
        if (fraction >= 1000000u) {
            fraction -= 1000000u;
            ++whole;
        }
        char digits[12];
        size_t d = 0;
        do {
            digits[d++] = char('0' + whole % 10);
            whole /= 10;
        } while (whole);
        while (d) buffer[n++] = digits[--d];
        if (fraction) {
            buffer[n++] = '.';
            char f[6];
            for (int i = 5; i >= 0; --i) {
                f[i] = char('0' + fraction % 10);
                fraction /= 10;
            }
            int last = 5;
            while (last > 0 && f[last] == '0') --last;
            for (int i = 0; i <= last; ++i) buffer[n++] = f[i];
        }
    }
    return std::string(buffer, n);
}
}  // namespace

TEST_CASE("the backwards formatter writes what the forwards one did, for every kind of number") {
    const float specials[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, 0.05f, 0.000001f, 0.0000004f, 0.0000005f, 999999999.0f,
                              1e9f, 4294967295.0f, 1e30f, -1e30f, 0.1f, 0.123456f, 7.000001f, 100.0f, 1000000.5f,
                              3.14159265f, -2.71828f, 1e-20f};
    for (float value : specials) CHECK(formatted(value) == formattedForwards(value));
    // Every power of two's neighbourhood and a spread of decimals, both signs.
    uint32_t state = 12345u;
    for (int i = 0; i < 200000; ++i) {
        state = state * 1664525u + 1013904223u;
        float value;
        std::memcpy(&value, &state, sizeof value);
        if (!(value == value)) continue;  // NaN: "huge" from both (checked below)
        REQUIRE(formatted(value) == formattedForwards(value));
        const float decimal = float(int32_t(state >> 8) % 2000000) * 0.001f;
        REQUIRE(formatted(decimal) == formattedForwards(decimal));
    }
    const float nan = std::numeric_limits<float>::quiet_NaN();
    CHECK(formatted(nan) == formattedForwards(nan));
    CHECK(formatted(-std::numeric_limits<float>::infinity()) == "-huge");
}
