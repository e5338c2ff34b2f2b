// Numbers and words into the fixed text buffers of STATUSTEXT (50 characters), without printf's
// float support (absent from avr-libc's default printf and costly on small targets).
#pragma once

#include <cstddef>

#include "read_only_data.hpp"  // this build's: firmware/app/read_only/<ram|flash>/, on the include path

namespace strapdown {

// "12.3456" or "-0.000123" style (up to six decimals, trailing zeros dropped; "huge" from 1e9 on);
// writes at most `capacity` − 1 characters and the terminating zero, returns how many characters.
size_t formatNumber(char* out, size_t capacity, float value);

// Appends `part` (or `value`, formatted as above) to the zero-terminated `text`, cut at `capacity`.
void appendText(char* text, size_t capacity, const char* part);
void appendNumber(char* text, size_t capacity, float value);
// Copies up to `size` characters of `from` and pads with zeros: MAVLink's fixed-width text fields,
// which hold no terminating zero when full (strncpy's job, which compilers warn about there).
void copyPadded(char* to, const char* from, size_t size);
// Appends a fixed text kept with the constant data (SD_TEXT).
void appendReadOnly(char* text, size_t capacity, const ReadOnlyText* part);

}  // namespace strapdown
