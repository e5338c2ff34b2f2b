#include <doctest/doctest.h>

#include <cstddef>
#include <cstring>

#include "app/settings_store.hpp"
#include "fake_platform.hpp"

using namespace strapdown;
using namespace strapdown_test;

TEST_CASE("CRC-32 is the IEEE one") {
    const char* text = "123456789";
    CHECK(crc32(reinterpret_cast<const uint8_t*>(text), 9) == 0xCBF43926u);
}

TEST_CASE("settings round-trip through storage, empty, corrupt and other-version records are refused") {
    ArrayStorage storage;
    DeviceSettings settings;
    CHECK(loadSettings(&storage, settings) == SettingsLoad::Empty);
    CHECK(loadSettings(nullptr, settings) == SettingsLoad::NoStorage);
    settings.mekf.gyroscopeNoise = 0.0123f;
    settings.calibration.magnetometer.bias[2] = -42.0f;
    REQUIRE(saveSettings(&storage, settings));

    DeviceSettings loaded;
    CHECK(loadSettings(&storage, loaded) == SettingsLoad::Loaded);
    CHECK(loaded.mekf.gyroscopeNoise == 0.0123f);
    CHECK(loaded.calibration.magnetometer.bias[2] == -42.0f);

    ArrayStorage corrupt = storage;
    corrupt.bytes[20] ^= 0x01;
    DeviceSettings untouched;
    CHECK(loadSettings(&corrupt, untouched) == SettingsLoad::Corrupt);
    CHECK(untouched.mekf.gyroscopeNoise == DeviceSettings().mekf.gyroscopeNoise);  // defaults kept

    ArrayStorage older = storage;
    older.bytes[4] = uint8_t(kSettingsVersion + 1);  // the version field
    CHECK(loadSettings(&older, untouched) == SettingsLoad::OtherVersion);
    // Records of versions 2 and 3, before AKF_ACC_TAU (issue 16) and before the gyroscope
    // temperature model (issue 18), are detected too.
    CHECK(kSettingsVersion == 4);
    for (uint8_t version : {2, 3}) {
        ArrayStorage previous = storage;
        previous.bytes[4] = version;
        previous.bytes[5] = 0;
        CHECK(loadSettings(&previous, untouched) == SettingsLoad::OtherVersion);
    }
}

TEST_CASE("the gyroscope temperature model and MAG_LEARN round-trip through storage") {
    ArrayStorage storage;
    DeviceSettings settings;
    CHECK(settings.inUse.gyroThermal.valid == 0.0f);  // not applied until fitted
    CHECK(settings.inUse.magneticLearning == 1);
    settings.inUse.gyroThermal.coefficients[2][1] = 0.75f;
    settings.inUse.gyroThermal.valid = 1.0f;
    settings.inUse.magneticLearning = 0;
    REQUIRE(saveSettings(&storage, settings));
    DeviceSettings loaded;
    REQUIRE(loadSettings(&storage, loaded) == SettingsLoad::Loaded);
    CHECK(loaded.inUse.gyroThermal.coefficients[2][1] == 0.75f);
    CHECK(loaded.inUse.gyroThermal.valid == 1.0f);
    CHECK(loaded.inUse.magneticLearning == 0);
}

namespace {
// The record's size this build has stored, from tests/app/CMakeLists.txt (0: not known for the
// variants it was configured with).
constexpr size_t kStoredSettingsSize = STRAPDOWN_STORED_SETTINGS_SIZE;
constexpr size_t roundedUp(size_t offset, size_t alignment) { return (offset + alignment - 1) / alignment * alignment; }
}  // namespace

// A record of another size than sizeof(DeviceSettings) is refused (loadSettings), so a layout that
// moves would throw away every stored calibration at a firmware update. The signing fields come
// from the build's signing folder (firmware/app/signing/mavlink/signing_settings.hpp) but must stay
// where stored records have them: flat, right after the radio settings, last. In a struct of their
// own they were 8-aligned as a whole and the record grew from 648 to 656 bytes natively.
TEST_CASE("the signing settings are flat and last in the settings record, where stored records have them") {
    CHECK(offsetof(DeviceSettings, signingEnabled) == offsetof(DeviceSettings, radio) + sizeof(RadioSettings));
    CHECK(offsetof(DeviceSettings, signingKey) == offsetof(DeviceSettings, signingEnabled) + 1);
    CHECK(sizeof DeviceSettings::signingKey == 32);
    CHECK(offsetof(DeviceSettings, signingTimestamp) ==
          roundedUp(offsetof(DeviceSettings, signingKey) + 32, alignof(uint64_t)));
    CHECK(sizeof(DeviceSettings) == roundedUp(offsetof(DeviceSettings, signingTimestamp) + 8, alignof(DeviceSettings)));

    // The size of the record the native build (CMake's default variants, tests/app/CMakeLists.txt)
    // has stored since version 4 wherever a uint64_t is 8-aligned in a struct: x86-64, arm64, armhf
    // (the Raspberry Pi), RV32 (the ESP32-C3) and lx106 (the ESP8266) alike.
    if (kStoredSettingsSize != 0 && alignof(DeviceSettings) == 8) CHECK(sizeof(DeviceSettings) == kStoredSettingsSize);

    ArrayStorage storage;
    DeviceSettings settings;
    settings.signingEnabled = 1;
    for (size_t i = 0; i < sizeof settings.signingKey; ++i) settings.signingKey[i] = uint8_t(i + 1);
    settings.signingTimestamp = 0x0123456789ABCDEFull;
    REQUIRE(saveSettings(&storage, settings));
    DeviceSettings loaded;
    REQUIRE(loadSettings(&storage, loaded) == SettingsLoad::Loaded);
    CHECK(loaded.signingEnabled == 1);
    CHECK(std::memcmp(loaded.signingKey, settings.signingKey, sizeof settings.signingKey) == 0);
    CHECK(loaded.signingTimestamp == 0x0123456789ABCDEFull);
}
