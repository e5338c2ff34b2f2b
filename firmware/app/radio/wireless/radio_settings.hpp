// The radio settings of boards that have a radio (ESP32), the virtual board and the tests: which
// link, the ground station's address, WiFi credentials, the ESP-NOW key. The build selects this
// directory or wired/ on its include path (as it selects the estimators): a board without a radio
// (the 8-bit AVR) carries none of it, in RAM or in its settings record.
#pragma once

#include <cstddef>
#include <cstdint>

namespace strapdown {

struct RadioSettings {
    uint8_t radioLink = 0;    // RadioLink
    uint8_t udpHost[4] = {};  // IPv4 of the ground station; 0.0.0.0: broadcast until one talks
    // Set with PARAM_EXT_SET (string_parameters.hpp); the password and the key are never sent back.
    char wifiSsid[33] = {};
    char wifiPassword[64] = {};
    uint8_t espNowKey[16] = {};
    uint8_t espNowEncrypted = 0;  // 1 once a key is set
};

}  // namespace strapdown

// Their entries in the parameter table (parameter_table.cpp) and the text parameters
// (string_parameters.cpp), expanded there with the table's own macros. The UDP port is held in
// DeviceSettings itself (udpPort, before serialBaud), where stored records have it.
#define STRAPDOWN_RADIO_PARAMETERS(UINT8, UINT16)                    \
    UINT16("LNK_UDP_PORT", udpPort, 1.0f, 65535.0f),                  \
        UINT8("LNK_RADIO", radio.radioLink, 0.0f, 4.0f),              \
        UINT8("LNK_UDP_IP0", radio.udpHost[0], 0.0f, 255.0f),         \
        UINT8("LNK_UDP_IP1", radio.udpHost[1], 0.0f, 255.0f),         \
        UINT8("LNK_UDP_IP2", radio.udpHost[2], 0.0f, 255.0f),         \
        UINT8("LNK_UDP_IP3", radio.udpHost[3], 0.0f, 255.0f),
#define STRAPDOWN_RADIO_STRINGS(TEXT, SECRET, KEY)                                          \
    TEXT("LNK_WIFI_SSID", radio.wifiSsid), SECRET("LNK_WIFI_PASS", radio.wifiPassword), \
        KEY("LNK_ESPNOW_KEY", radio.espNowKey, radio.espNowEncrypted),
