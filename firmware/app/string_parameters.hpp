// The settings that are text or keys, which MAVLink's float parameters cannot carry: they travel
// as extended parameters (PARAM_EXT_SET / PARAM_EXT_REQUEST_READ / PARAM_EXT_REQUEST_LIST →
// PARAM_EXT_VALUE, PARAM_EXT_ACK), as custom-type strings of up to 128 characters.
//
// The WiFi password and the ESP-NOW key are secrets: they can be set, but are never sent back —
// their value reads as "set" or "" (not set) — and only over USB serial (the wired link), as the
// signing key, so nobody on the radio can change where the board connects.
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/device_settings.hpp"

namespace strapdown {

enum class StringKind : uint8_t { Text, Secret, HexKey16 };

struct StringParameterInfo {
    const char* name;  // ≤ 16 characters
    StringKind kind;
    uint16_t offset;      // into DeviceSettings
    uint8_t capacity;     // bytes there (text: including the terminating NUL)
    uint16_t flagOffset;  // keys: the byte that says a key is set
};

enum class StringSet : uint8_t { Ok, UnknownName, TooLong, NotHex, NotOverUsb };

size_t stringParameterCount();
// The same, known to the compiler: a build without text parameters (no radio) leaves the PARAM_EXT
// protocol out (parameter_protocol.cpp).
#define STRAPDOWN_STRING_PARAMETER_ONE(...) 1
constexpr int kStringParameterOnes[] = {STRAPDOWN_RADIO_STRINGS(STRAPDOWN_STRING_PARAMETER_ONE, STRAPDOWN_STRING_PARAMETER_ONE,
                                                                STRAPDOWN_STRING_PARAMETER_ONE) 0};
#undef STRAPDOWN_STRING_PARAMETER_ONE
constexpr bool kHasStringParameters = sizeof kStringParameterOnes > sizeof(int);
const StringParameterInfo& stringParameterInfo(size_t index);
int findStringParameter(const char* name);  // up to 16 characters, NUL-terminated or not; −1 if none

// What PARAM_EXT_VALUE carries for the parameter: text as it is; secrets "set" or "".
void stringParameterValue(const DeviceSettings& settings, size_t index, char (&value)[129]);
// Sets from up to 128 characters (NUL-terminated or not). `overUsb`: the request came on the wired link.
StringSet setStringParameter(DeviceSettings& settings, size_t index, const char* value, bool overUsb);
const char* describe(StringSet result);

}  // namespace strapdown
