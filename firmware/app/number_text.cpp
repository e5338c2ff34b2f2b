#include "app/number_text.hpp"

#include <cstdint>
#include <cstring>

namespace strapdown {

namespace {
// The decimal digits of `number`, at least `minimum` of them (leading zeros), written backwards
// ending before `end`; returns where they begin. One loop for the whole part and the fraction.
// Out of line: its two calls were two copies.
[[gnu::noinline]] char* digitsBefore(char* end, uint32_t number, int minimum) {
    do {
        *--end = char('0' + number % 10);
        number /= 10;
        --minimum;
    } while (number != 0 || minimum > 0);
    return end;
}

// Written backwards ending before `end` (the fraction, the point, the whole part, the sign), so
// that neither part needs a second buffer to reverse its digits: one digit loop, not three. Returns
// where the number begins; it takes at most kNumberCharacters.
constexpr size_t kNumberCharacters = 18;  // "-999999999.999999"
char* numberBefore(char* end, float value) {
    char* begin = end;
    const bool negative = value < 0;
    if (negative) value = -value;
    if (!(value < 1e9f)) {
        begin -= 4;  // by character: a string literal would be a copy in RAM on the AVR
        begin[0] = 'h', begin[1] = 'u', begin[2] = 'g', begin[3] = 'e';
    } else {
        uint32_t whole = uint32_t(value);
        uint32_t fraction = uint32_t((value - float(whole)) * 1e6f + 0.5f);
        if (fraction >= 1000000u) {
            fraction -= 1000000u;
            ++whole;
        }
        if (fraction) {  // six digits, the trailing zeros dropped
            int digits = 6;
            while (fraction % 10 == 0) {
                fraction /= 10;
                --digits;
            }
            begin = digitsBefore(begin, fraction, digits);
            *--begin = '.';
        }
        begin = digitsBefore(begin, whole, 1);
    }
    if (negative) *--begin = '-';
    return begin;
}
}  // namespace

size_t formatNumber(char* out, size_t capacity, float value) {
    char buffer[kNumberCharacters];
    char* const end = buffer + sizeof buffer;
    const char* begin = numberBefore(end, value);
    const size_t n = size_t(end - begin);
    const size_t length = n < capacity - 1 ? n : capacity - 1;
    std::memcpy(out, begin, length);
    out[length] = '\0';
    return length;
}

void appendText(char* text, size_t capacity, const char* part) {
    const size_t used = std::strlen(text);
    std::strncat(text, part, capacity - used - 1);
}

void copyPadded(char* to, const char* from, size_t size) {
    size_t i = 0;
    for (; i < size && from[i] != '\0'; ++i) to[i] = from[i];
    for (; i < size; ++i) to[i] = '\0';
}

void appendReadOnly(char* text, size_t capacity, const ReadOnlyText* part) {
    const size_t used = std::strlen(text);
    if (used + 1 >= capacity) return;
    readOnlyTextCopy(text + used, part, capacity - used - 1);
    text[capacity - 1] = '\0';
}

// Formatted into a buffer that ends with the zero, and appended from where the number begins: no
// copy of it into a second buffer first.
void appendNumber(char* text, size_t capacity, float value) {
    char buffer[kNumberCharacters + 1];
    buffer[kNumberCharacters] = '\0';
    appendText(text, capacity, numberBefore(buffer + kNumberCharacters, value));
}

}  // namespace strapdown
