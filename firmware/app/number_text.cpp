#include "app/number_text.hpp"

#include <cstdint>
#include <cstring>

namespace strapdown {

size_t formatNumber(char* out, size_t capacity, float value) {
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
    const size_t length = n < capacity - 1 ? n : capacity - 1;
    std::memcpy(out, buffer, length);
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

void appendNumber(char* text, size_t capacity, float value) {
    char number[24];
    formatNumber(number, sizeof number, value);
    appendText(text, capacity, number);
}

}  // namespace strapdown
