// Where the application's constant tables and texts live, on the AVR: in flash (PROGMEM), read
// with avr-libc's _P functions. avr-gcc places constant data in RAM otherwise (the AVR's flash is
// another address space, which ordinary loads do not reach), and the parameter table with its
// names and the fixed STATUSTEXT lines are more than the ATmega328P's 2 KB of RAM (measured:
// README "Arduino AVR"). The same interface in ordinary memory: ../ram/read_only_data.hpp.
#pragma once

#include <stddef.h>
#include <avr/pgmspace.h>

#define SD_READ_ONLY PROGMEM
#define SD_TEXT(literal) (reinterpret_cast<const ::strapdown::ReadOnlyText*>(PSTR(literal)))

namespace strapdown {

struct ReadOnlyText;

inline void readOnlyCopy(void* to, const void* from, size_t size) { memcpy_P(to, from, size); }
inline uint8_t readOnlyByte(const uint8_t* from) { return pgm_read_byte(from); }
inline uint16_t readOnlyWord(const uint16_t* from) { return pgm_read_word(from); }
inline size_t readOnlyLength(const ReadOnlyText* text) { return strlen_P(reinterpret_cast<const char*>(text)); }
inline void readOnlyTextCopy(char* to, const ReadOnlyText* text, size_t size) {
    strncpy_P(to, reinterpret_cast<const char*>(text), size);
}
inline int readOnlyCompare(const char* name, const char* readOnlyName, size_t size) {
    return strncmp_P(name, readOnlyName, size);
}

}  // namespace strapdown
