// Where the application's constant tables and texts live (the parameter table, the fixed
// STATUSTEXT lines), and how it reads them: here, on every board with one address space, in
// ordinary memory, read as it is. The AVR keeps them in flash instead (../flash/), where avr-gcc
// would otherwise copy every one into its 2-8 KB of RAM at boot. The build selects one of the two
// folders on its include path, so the application reads both the same way without an #ifdef.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

// On the definition of a constant table: where it is kept (nothing to say here).
#define SD_READ_ONLY
// A text literal kept with the constant data: a `const ReadOnlyText*`.
#define SD_TEXT(literal) (reinterpret_cast<const ::strapdown::ReadOnlyText*>(literal))

namespace strapdown {

// A zero-terminated text in read-only data, which only the functions below may read (on the AVR
// it is not in the data address space).
struct ReadOnlyText;

// The text itself: here, where read-only data is ordinary memory, for a board's own log lines.
inline const char* plainText(const ReadOnlyText* text) { return reinterpret_cast<const char*>(text); }
// And the other way: any text is read-only data here (a driver's modelName() for DeviceConfig).
inline const ReadOnlyText* readOnlyText(const char* text) { return reinterpret_cast<const ReadOnlyText*>(text); }

inline void readOnlyCopy(void* to, const void* from, size_t size) { std::memcpy(to, from, size); }
// One byte of a read-only table.
inline uint8_t readOnlyByte(const uint8_t* from) { return *from; }
// One 16-bit word of a read-only table.
inline uint16_t readOnlyWord(const uint16_t* from) { return *from; }
inline size_t readOnlyLength(const ReadOnlyText* text) { return std::strlen(reinterpret_cast<const char*>(text)); }
// strncpy of the read-only text into `to`: up to `size` characters, the rest zeros.
inline void readOnlyTextCopy(char* to, const ReadOnlyText* text, size_t size) {
    const char* from = reinterpret_cast<const char*>(text);
    size_t i = 0;
    for (; i < size && from[i] != '\0'; ++i) to[i] = from[i];
    for (; i < size; ++i) to[i] = '\0';
}
// strncmp of `name` (ordinary memory) with a read-only one.
inline int readOnlyCompare(const char* name, const char* readOnlyName, size_t size) {
    return std::strncmp(name, readOnlyName, size);
}

}  // namespace strapdown
