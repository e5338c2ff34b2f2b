// The device's MAVLink parameters: every field of DeviceSettings that a user may set, with its
// name (≤ 16 characters, MAVLink's limit), type and valid range; a set is validated here and a
// refused one leaves the old value.
//
// On the wire (MAVLink parameter protocol, "Parameter encoding"): every integer parameter is
// declared MAV_PARAM_TYPE_INT32, whatever its size in DeviceSettings, and travels bytewise (its
// four bytes in the float field; MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE in AUTOPILOT_VERSION),
// as PX4 does and as MAVSDK and QGroundControl read every autopilot but ArduPilot. A PARAM_SET may
// come in any numeric type: REAL32 (MAVProxy sends every value so) is converted to the parameter's
// type, integer types are read bytewise in their own width; then the range and whole-number checks.
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/device_settings.hpp"

namespace strapdown {

// How a parameter is held in DeviceSettings (its wire type is mavParameterType's).
enum class ParameterType : uint8_t { Real32, Uint8, Uint16, Uint32 };

// One entry of the table, which is kept with the constant data (read_only_data.hpp: in flash on
// the AVR), so it is read out by value.
constexpr size_t kParameterNameCapacity = 17;  // MAVLink's 16 characters and a NUL
struct ParameterInfo {
    char name[kParameterNameCapacity];
    ParameterType type;
    uint16_t offset;  // into DeviceSettings
    float minimum;
    float maximum;
};

enum class ParameterSet : uint8_t { Ok, UnknownName, WrongType, NotFinite, OutOfRange, NotInteger };

size_t parameterCount();
ParameterInfo parameterInfo(size_t index);
// Index of the parameter called `name` (up to 16 characters, NUL-terminated or not), or −1.
int findParameter(const char* name);
// Index of the parameter held at `offset` in DeviceSettings (offsetof), or −1.
int findParameterAt(size_t offset);
float getParameter(const DeviceSettings& settings, size_t index);  // the value (an integer's, as a float)
// PARAM_VALUE.param_value: the value in the parameter's wire encoding (bytewise for integers);
// `info` is parameterInfo()'s for the parameter (one walk of the table for a PARAM_VALUE).
float encodeParameter(const DeviceSettings& settings, size_t index);
float encodeParameter(const DeviceSettings& settings, const ParameterInfo& info);
// Validates and sets the value; 0 for `mavType` takes `value` as it is.
ParameterSet setParameter(DeviceSettings& settings, size_t index, float value, uint8_t mavType);
ParameterSet setParameter(DeviceSettings& settings, const ParameterInfo& info, float value);
// The number PARAM_SET's param_value and param_type stand for (the sender's encoding, above);
// false for a type no parameter here can take (64-bit, custom).
bool decodeWireValue(float wireValue, uint8_t mavType, float& value);
uint8_t mavParameterType(ParameterType type);  // MAV_PARAM_TYPE_REAL32 or MAV_PARAM_TYPE_INT32
// The stream (StreamId) whose interval an SR_* parameter holds, or −1 for any other parameter.
int streamOfParameter(size_t index);

}  // namespace strapdown
