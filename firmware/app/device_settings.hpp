// Everything a user can set on the device, as one plain struct: it is what the parameter protocol
// reads and writes (parameter_table.hpp) and what storage keeps (settings_store.hpp).
#pragma once

#include <cstdint>

#include "app/stream_table.hpp"
#include "core/compensation.hpp"
#include "estimator_settings.hpp"  // this build's: firmware/app/estimators/<choice>/, on the include path
#include "in_use_calibration.hpp"  // firmware/app/in_use/<full|none>/, on the include path
#include "radio_settings.hpp"  // firmware/app/radio/<wireless|wired>/, on the include path
#include "signing_settings.hpp"  // firmware/app/signing/<mavlink|none>/, on the include path

namespace strapdown {

// The radio link a board brings up beside USB serial (LNK_RADIO); a board without the radio
// ignores the choice and says so.
enum class RadioLink : uint8_t { None = 0, WifiUdp = 1, BluetoothSpp = 2, BluetoothLe = 3, EspNow = 4 };
// A set of links, one bit per RadioLink (DeviceConfig::radioLinks: what the board's chip carries).
constexpr uint8_t radioLinkBit(RadioLink link) { return uint8_t(1u << uint8_t(link)); }
constexpr uint8_t kAllRadioLinks = 0x1F;

enum class EstimatorKind : uint8_t { Mekf = 0, AquaKalmanFilter = 1 };  // = STRAPDOWN_ESTIMATOR

// The defaults a board may change (DeviceConfig's BoardDefaults), written once for both.
constexpr uint8_t kDefaultEstimator = 0;        // the MEKF
constexpr float kDefaultSampleRateHz = 200.0f;  // the platform's IMU rate, applied at boot
constexpr uint32_t kDefaultSerialBaud = 921600;
constexpr uint16_t kDefaultUdpPort = 14550;  // where a WiFi board sends: the port ground stations listen on

struct DeviceSettings {
    // Out of line (settings_store.cpp): the defaults below are some 450 bytes of stores, which
    // inlined at every place a DeviceSettings is made cost the AVR kilobytes of flash.
    DeviceSettings();

    uint8_t estimator = kDefaultEstimator;  // STRAPDOWN_ESTIMATOR: 0 MEKF, 1 AQUA-KF
    uint8_t gyroBiasAtBoot = 1;  // measure the gyroscope bias at start-up when the board is still
    STRAPDOWN_ESTIMATOR_SETTINGS  // the filters' parameters: mekf, aquaKf (estimator_settings.hpp)
    SensorCalibration calibration{};
    InUseSettings inUse;  // in_use_calibration.hpp of this build: gyroscope b(T), MAG_LEARN (empty on the AVR)
    // Sampling and streams: µs between frames, 0 = every estimator step, −1 = off.
    // sampleRateHz .. serialBaud: their defaults (kDefaultSampleRateHz, the stream table's intervals,
    // kDefaultUdpPort, kDefaultSerialBaud) copied by the constructor in one piece from an image kept with the
    // constant data (settings_store.cpp, in flash on the AVR): initialisers here were a store each
    // (and an array initialiser made avr-gcc copy from an image in .data, which on the AVR is RAM).
    float sampleRateHz;  // the platform's IMU rate, applied at boot
    // The streams' intervals (SR_*), their defaults from the stream table (stream_table.hpp).
    float streamIntervalUs[kStreamCount];
    // Links, applied at boot by platforms that have them.
    uint16_t udpPort;      // where a WiFi board sends (a ground station's port): kDefaultUdpPort
    uint32_t serialBaud;   // USB serial: kDefaultSerialBaud
    RadioSettings radio;  // radio_settings.hpp of this build: empty on boards without a radio
    // MAVLink 2 signing, set over USB serial only (SETUP_SIGNING): signingEnabled, signingKey[32],
    // signingTimestamp (signing_settings.hpp of this build: none on boards without signing). Flat
    // and last, where stored records have them.
    STRAPDOWN_SIGNING_SETTINGS
};

}  // namespace strapdown
