// The settings record in non-volatile storage: a header (magic, version, size, CRC-32 of the
// payload) and the DeviceSettings bytes. A record that is absent, corrupt or of another version
// is detected, never loaded; the caller then keeps its defaults and says why.
#pragma once

#include <cstddef>
#include <cstdint>

#include "app/device_settings.hpp"
#include "ports/storage.hpp"
#include "read_only_data.hpp"  // this build's: firmware/app/read_only/<ram|flash>/, on the include path

namespace strapdown {

constexpr uint16_t kSettingsVersion = 4;  // bump when DeviceSettings changes meaning (2: radio link, WiFi, ESP-NOW key; 3: AKF_ACC_TAU; 4: gyro temperature model, MAG_LEARN)

enum class SettingsLoad : uint8_t { Loaded, Empty, Corrupt, OtherVersion, NoStorage };

uint32_t crc32(const uint8_t* data, size_t length, uint32_t crc = 0);

SettingsLoad loadSettings(Storage* storage, DeviceSettings& settings);  // leaves `settings` alone unless Loaded
bool saveSettings(Storage* storage, const DeviceSettings& settings);
const ReadOnlyText* describe(SettingsLoad result);  // kept with the constant data (SD_TEXT)

}  // namespace strapdown
