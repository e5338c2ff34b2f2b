#include "app/string_parameters.hpp"

#include <cstddef>
#include <cstring>

#include "ports/hex_key.hpp"

namespace strapdown {
namespace {

#define SD_FIELD(member) uint16_t(offsetof(DeviceSettings, member)), uint8_t(sizeof(static_cast<DeviceSettings*>(nullptr)->member))
#define SD_PLAIN_TEXT(name, member) {name, StringKind::Text, SD_FIELD(member), 0}
#define SD_SECRET(name, member) {name, StringKind::Secret, SD_FIELD(member), 0}
#define SD_KEY(name, member, flag) {name, StringKind::HexKey16, SD_FIELD(member), uint16_t(offsetof(DeviceSettings, flag))}

// This build's text parameters (radio_settings.hpp), and an end marker (a build without a radio has none).
const StringParameterInfo kStrings[] = {STRAPDOWN_RADIO_STRINGS(SD_PLAIN_TEXT, SD_SECRET, SD_KEY){nullptr, StringKind::Text, 0, 0, 0}};

#undef SD_FIELD
#undef SD_PLAIN_TEXT
#undef SD_SECRET
#undef SD_KEY

size_t boundedLength(const char* text, size_t limit) {
    size_t n = 0;
    while (n < limit && text[n] != '\0') ++n;
    return n;
}

}  // namespace

size_t stringParameterCount() {
    size_t n = 0;  // counted up to the end marker (a build without a radio has no entry before it)
    while (kStrings[n].name != nullptr) ++n;
    return n;
}
const StringParameterInfo& stringParameterInfo(size_t index) { return kStrings[index]; }

int findStringParameter(const char* name) {
    for (size_t i = 0; kStrings[i].name != nullptr; ++i)
        if (std::strncmp(kStrings[i].name, name, 16) == 0) return int(i);
    return -1;
}

void stringParameterValue(const DeviceSettings& settings, size_t index, char (&value)[129]) {
    std::memset(value, 0, sizeof value);
    const StringParameterInfo& info = kStrings[index];
    const auto* field = reinterpret_cast<const char*>(&settings) + info.offset;
    switch (info.kind) {
        case StringKind::Text:
            std::memcpy(value, field, boundedLength(field, info.capacity - 1));
            break;
        case StringKind::Secret:
            if (field[0] != '\0') std::memcpy(value, "set", 3);
            break;
        case StringKind::HexKey16:
            if (reinterpret_cast<const uint8_t*>(&settings)[info.flagOffset]) std::memcpy(value, "set", 3);
            break;
    }
}

StringSet setStringParameter(DeviceSettings& settings, size_t index, const char* value, bool overUsb) {
    if (index >= stringParameterCount()) return StringSet::UnknownName;
    const StringParameterInfo& info = kStrings[index];
    if (info.kind != StringKind::Text && !overUsb) return StringSet::NotOverUsb;
    auto* field = reinterpret_cast<char*>(&settings) + info.offset;
    const size_t length = boundedLength(value, 128);
    if (info.kind == StringKind::HexKey16) {
        uint8_t& keySet = reinterpret_cast<uint8_t*>(&settings)[info.flagOffset];
        if (length == 0) {  // an empty key: encryption off
            std::memset(field, 0, info.capacity);
            keySet = 0;
            return StringSet::Ok;
        }
        uint8_t key[16];
        if (info.capacity != sizeof key || !parseHexKey16(value, length, key)) return StringSet::NotHex;
        std::memcpy(field, key, sizeof key);
        keySet = 1;
        return StringSet::Ok;
    }
    if (length > size_t(info.capacity - 1)) return StringSet::TooLong;
    std::memset(field, 0, info.capacity);
    std::memcpy(field, value, length);
    return StringSet::Ok;
}

const char* describe(StringSet result) {
    switch (result) {
        case StringSet::Ok: return "set";
        case StringSet::UnknownName: return "unknown parameter";
        case StringSet::TooLong: return "too long";
        case StringSet::NotHex: return "not 32 hex digits";
        case StringSet::NotOverUsb: return "set over USB serial only";  // STATUSTEXT: 50 characters with the name
    }
    return "refused";
}

}  // namespace strapdown
