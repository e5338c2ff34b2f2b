#include "app/settings_store.hpp"

#include <cstddef>
#include <cstring>

namespace strapdown {
namespace {

constexpr uint32_t kMagic = 0x52505344u;  // "DSPR"

struct RecordHeader {
    uint32_t magic;
    uint16_t version;
    uint16_t size;
    uint32_t crc;
};

// The defaults of DeviceSettings' members sampleRateHz .. serialBaud (the streams' intervals from
// the stream table, stream_table.hpp), laid out as they are there, kept with the constant data (in
// flash on the AVR) and copied in one call: their stores were ~150 bytes of AVR code.
struct SamplingAndLinkDefaults {
    float sampleRateHz;
    float streamIntervalUs[kStreamCount];
    uint16_t udpPort;
    uint32_t serialBaud;
};
#define STRAPDOWN_STREAM_DEFAULT(id, message, parameter, interval) interval,
constexpr SamplingAndLinkDefaults kSamplingAndLinkDefaults SD_READ_ONLY = {
    kDefaultSampleRateHz, {STRAPDOWN_STREAMS(STRAPDOWN_STREAM_DEFAULT)}, kDefaultUdpPort, kDefaultSerialBaud};
#undef STRAPDOWN_STREAM_DEFAULT
// The same members at the same places (the padding too, on boards that align them): the stored
// record's layout (tests/app/test_settings_store.cpp) is DeviceSettings', unchanged.
constexpr size_t kFirstDefault = offsetof(DeviceSettings, sampleRateHz);
static_assert(offsetof(DeviceSettings, streamIntervalUs) - kFirstDefault == offsetof(SamplingAndLinkDefaults, streamIntervalUs) &&
                  offsetof(DeviceSettings, udpPort) - kFirstDefault == offsetof(SamplingAndLinkDefaults, udpPort) &&
                  offsetof(DeviceSettings, serialBaud) - kFirstDefault == offsetof(SamplingAndLinkDefaults, serialBaud) &&
                  sizeof DeviceSettings::streamIntervalUs == sizeof SamplingAndLinkDefaults::streamIntervalUs,
              "the defaults' image is laid out as DeviceSettings' sampleRateHz .. serialBaud");
constexpr size_t kDefaultsSize = offsetof(SamplingAndLinkDefaults, serialBaud) + sizeof(uint32_t);  // no tail padding copied

}  // namespace

DeviceSettings::DeviceSettings() {
    readOnlyCopy(&sampleRateHz, &kSamplingAndLinkDefaults, kDefaultsSize);
}

// Out of line: one copy for the load and the save, which the AVR's link-time optimisation inlined
// into both.
[[gnu::noinline]] uint32_t crc32(const uint8_t* data, size_t length, uint32_t crc) {
    // CRC-32 (IEEE 802.3, reflected 0xEDB88320), bitwise: no table, for the smallest boards.
    crc = ~crc;
    for (const uint8_t* const end = data + length; data != end; ++data) {
        crc ^= *data;
        for (uint8_t bit = 0; bit < 8; ++bit) {
            // A branch on the low byte's bit, not a mask of 0 − (crc & 1): 32-bit masks on the AVR.
            const bool low = uint8_t(crc) & 1u;
            crc >>= 1;
            if (low) crc ^= 0xEDB88320u;
        }
    }
    return ~crc;
}

SettingsLoad loadSettings(Storage* storage, DeviceSettings& settings) {
    if (storage == nullptr) return SettingsLoad::NoStorage;
    RecordHeader header;
    if (storage->capacity() < sizeof header + sizeof settings ||
        !storage->read(0, reinterpret_cast<uint8_t*>(&header), sizeof header))
        return SettingsLoad::Empty;
    if (header.magic != kMagic) return SettingsLoad::Empty;
    if (header.version != kSettingsVersion || header.size != sizeof(DeviceSettings)) return SettingsLoad::OtherVersion;
    // The CRC over the stored payload first, read a byte at a time (once, at boot: a few hundred
    // reads), then the payload straight into `settings`: no second DeviceSettings (~370-450 bytes)
    // on the stack of a load, which on the ATmega328P was its deepest path (937 bytes against 776
    // for any other, measured in simavr), nor a buffer of pieces and their lengths.
    uint32_t crc = 0;
    for (size_t offset = sizeof header; offset < sizeof header + sizeof settings; ++offset) {
        uint8_t byte;
        if (!storage->read(offset, &byte, 1)) return SettingsLoad::Corrupt;
        crc = crc32(&byte, 1, crc);
    }
    if (crc != header.crc) return SettingsLoad::Corrupt;
    // The bytes just checked; a storage that fails to read them again a moment later is not one
    // this can guard against (`settings` would then hold part of the valid record).
    if (!storage->read(sizeof header, reinterpret_cast<uint8_t*>(&settings), sizeof settings)) return SettingsLoad::Corrupt;
    return SettingsLoad::Loaded;
}

bool saveSettings(Storage* storage, const DeviceSettings& settings) {
    if (storage == nullptr || storage->capacity() < sizeof(RecordHeader) + sizeof settings) return false;
    RecordHeader header{kMagic, kSettingsVersion, uint16_t(sizeof settings),
                        crc32(reinterpret_cast<const uint8_t*>(&settings), sizeof settings)};
    // Payload first, header last: a power cut in between leaves the old header's CRC failing.
    return storage->write(sizeof header, reinterpret_cast<const uint8_t*>(&settings), sizeof settings) &&
           storage->write(0, reinterpret_cast<const uint8_t*>(&header), sizeof header);
}

// Tests, not a switch: avr-gcc made the switch a table of the texts' addresses, which it keeps in
// RAM (.data, 8 bytes of the ATmega328P's 2 KB).
const ReadOnlyText* describe(SettingsLoad result) {
    if (result == SettingsLoad::Loaded) return SD_TEXT("settings loaded");
    if (result == SettingsLoad::Empty) return SD_TEXT("no stored settings: defaults");
    if (result == SettingsLoad::Corrupt) return SD_TEXT("stored settings corrupt (CRC): defaults");
    if (result == SettingsLoad::OtherVersion) return SD_TEXT("stored settings of another version: defaults");
    return SD_TEXT("no storage: defaults");  // SettingsLoad::NoStorage
}

}  // namespace strapdown
