// Where the estimator core's constant images live, on the AVR: in flash (PROGMEM), copied out with
// avr-libc's memcpy_P. avr-gcc otherwise places constant data in RAM (the flash is another address
// space, which ordinary loads do not reach), and the ATmega328P has no RAM to spare for a copy of
// the defaults that the settings already hold. The same interface in ordinary memory:
// ../ram/core_read_only.hpp; the build selects one of the two folders on its include path (the
// AVR Makefile and platformio.ini's AVR environments this one), so the core reads both the same way
// without an #ifdef. The application's own tables: firmware/app/read_only/ (the same choice).
#pragma once

#include <stddef.h>
#include <avr/pgmspace.h>

// On the definition of a constant image: kept in flash.
#define SD_CORE_READ_ONLY PROGMEM

namespace strapdown {

// Copies `size` bytes of a constant image (defined SD_CORE_READ_ONLY) into RAM.
inline void coreReadOnlyCopy(void* to, const void* from, size_t size) { memcpy_P(to, from, size); }

}  // namespace strapdown
