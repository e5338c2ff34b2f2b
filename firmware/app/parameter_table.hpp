// The device's MAVLink parameters: every field of DeviceSettings that a user may set, with its
// name (≤ 16 characters, MAVLink's limit), type and valid range. Values travel as MAVLink floats
// (C-cast encoding, MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST); a set is validated here and a
// refused one leaves the old value.
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/device_settings.hpp"

namespace strapdown {

enum class ParameterType : uint8_t { Real32, Uint8, Uint16, Uint32 };  // MAV_PARAM_TYPE_REAL32 / UINT8 / UINT16 / UINT32

struct ParameterInfo {
    const char* name;
    ParameterType type;
    uint16_t offset;  // into DeviceSettings
    float minimum;
    float maximum;
};

enum class ParameterSet : uint8_t { Ok, UnknownName, WrongType, NotFinite, OutOfRange, NotInteger };

size_t parameterCount();
const ParameterInfo& parameterInfo(size_t index);
// Index of the parameter called `name` (up to 16 characters, NUL-terminated or not), or −1.
int findParameter(const char* name);
float getParameter(const DeviceSettings& settings, size_t index);
// Validates and sets; `mavType` is the MAV_PARAM_TYPE the sender claims (0: do not check).
ParameterSet setParameter(DeviceSettings& settings, size_t index, float value, uint8_t mavType);
uint8_t mavParameterType(ParameterType type);

}  // namespace strapdown
