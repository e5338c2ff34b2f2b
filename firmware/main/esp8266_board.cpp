// The ESP8266 board firmware (Wemos D1 mini, NodeMCU; Arduino framework, the esp8266 core): an
// MPU-6050 or MPU-9250 on I²C (D2 = GPIO4 SDA, D1 = GPIO5 SCL), the device application, USB serial
// always and one radio link — WiFi UDP (LNK_RADIO 1) or ESP-NOW to the ESP32 gateway (4), the same
// LNK_* parameters and `strapdown setup` flow as the ESP32; the chip has no Bluetooth: 2 and 3 are
// refused (DeviceConfig::radioLinks), and a record that holds one leaves USB serial only. Settings in flash (EEPROM emulation), the same record as every board.
//
// One core, no RTOS tasks: the Arduino loop runs the application and then the radio; the WiFi stack
// runs between loop() calls (the core's yield), so loop() never blocks.
#include <Arduino.h>
#include <ESP8266WiFi.h>
#include <Wire.h>

#include <cstdio>

#include "app/device_application.hpp"
#include "app/settings_store.hpp"
#include "comms/espnow_node_link.hpp"
#include "comms/merged_link.hpp"
#include "comms/wifi_connection_policy.hpp"
#include "core/compensation.hpp"
#include "drivers/mpu9250.hpp"
#include "platform/esp8266/eeprom_storage.hpp"
#include "platform/esp8266/esp8266_clock.hpp"
#include "platform/esp8266/espnow_radio.hpp"
#include "platform/esp8266/udp_link.hpp"
#include "platform/esp8266/usb_serial_link.hpp"
#include "platform/esp8266/wire_bus.hpp"

using namespace strapdown;

namespace {

constexpr int kSda = STRAPDOWN_I2C_SDA, kScl = STRAPDOWN_I2C_SCL;
// What the chip carries: no Bluetooth, so the application refuses LNK_RADIO 2 and 3 (a STATUSTEXT).
constexpr uint8_t kEsp8266RadioLinks =
    radioLinkBit(RadioLink::None) | radioLinkBit(RadioLink::WifiUdp) | radioLinkBit(RadioLink::EspNow);

// The radio the settings chose, or none: the application sees USB serial and this as one link.
class ChosenRadio : public Link {
public:
    Link* link = nullptr;
    size_t write(const uint8_t* data, size_t length) override { return link != nullptr ? link->write(data, length) : length; }
    size_t read(uint8_t* buffer, size_t capacity) override { return link != nullptr ? link->read(buffer, capacity) : 0; }
};

Esp8266Clock clock_;
Esp8266EepromStorage storage;
Esp8266WireBus bus(Wire);
Esp8266SerialLink usb(Serial);
ChosenRadio radio;
MergedLink merged(usb, radio);
// The MPU family, with or without its AK8963 (looked for, not assumed); nothing answering is
// reported in SYS_STATUS and retried by the driver.
Mpu9250 mpu(bus, clock_);
const char* imuName = "no IMU found";
DeviceApplication* application = nullptr;

Esp8266UdpLink udp;
Esp8266EspNowRadio espNowRadio;
EspNowNodeLink* espNow = nullptr;
WifiConnectionPolicy* wifiPolicy = nullptr;
DeviceSettings boot;  // the stored settings, read once at boot for what only applies then

void serviceWifi() {
    switch (wifiPolicy->update(clock_.microseconds(), WiFi.status() == WL_CONNECTED)) {
        case WifiAction::ConnectStation: WiFi.begin(boot.radio.wifiSsid, boot.radio.wifiPassword); break;
        case WifiAction::StartAccessPoint: WiFi.softAP("strapdown", nullptr); break;
        case WifiAction::None: break;
    }
}

void startRadio(uint8_t systemId) {  // systemId: what the ESP-NOW hello speaks as
    switch (RadioLink(boot.radio.radioLink)) {
        case RadioLink::WifiUdp: {
            WiFi.mode(WIFI_AP_STA);              // the access point can stay up while the station is retried
            WiFi.setSleepMode(WIFI_NONE_SLEEP);  // modem sleep adds up to 100 ms of latency
            WiFi.setAutoReconnect(false);        // the policy retries, with its back-off
            static WifiConnectionPolicy policy(boot.radio.wifiSsid[0] != '\0');
            wifiPolicy = &policy;
            char host[16] = {};
            snprintf(host, sizeof host, "%u.%u.%u.%u", boot.radio.udpHost[0], boot.radio.udpHost[1], boot.radio.udpHost[2],
                     boot.radio.udpHost[3]);
            const bool anyHost = (boot.radio.udpHost[0] | boot.radio.udpHost[1] | boot.radio.udpHost[2] | boot.radio.udpHost[3]) != 0;
            udp.begin(boot.udpPort, anyHost ? host : nullptr, boot.udpPort);
            radio.link = &udp;
            break;
        }
        case RadioLink::EspNow: {
            WiFi.mode(WIFI_STA);
            WiFi.setSleepMode(WIFI_NONE_SLEEP);
            if (espNowRadio.begin(boot.radio.espNowEncrypted ? boot.radio.espNowKey : nullptr)) {
                static EspNowNodeLink link(espNowRadio, clock_, 1, 2000, systemId);
                espNow = &link;
                radio.link = espNow;
            }
            break;
        }
        case RadioLink::BluetoothSpp:  // no Bluetooth on the ESP8266 (refused as a setting): USB serial only
        case RadioLink::BluetoothLe:
        case RadioLink::None:
            WiFi.mode(WIFI_OFF);
            break;
    }
}

}  // namespace

void setup() {
    storage.begin();
    if (loadSettings(&storage, boot) != SettingsLoad::Loaded) boot = DeviceSettings();
    usb.begin(boot.serialBaud);
    bus.begin(kSda, kScl);
    imuName = modelName(mpu.begin());  // the application reports the IMU unhealthy in SYS_STATUS if none

    static DeviceConfig config;
    config.boardName = SD_TEXT(STRAPDOWN_BOARD_NAME);
    config.imuName = readOnlyText(imuName);
    config.radioLinks = kEsp8266RadioLinks;
    config.nominalSamplePeriod = 1.0f / boot.sampleRateHz;
    // Nominal sensitivities of the driver's ranges (±8 g, ±1000 °/s, the AK8963's 0.15 µT/LSB):
    // the calibration, when stored, replaces them.
    config.defaults.accelerometerSensitivity = mpu.inertial().accelerometerSensitivity();
    config.defaults.gyroscopeSensitivity = mpu.inertial().gyroscopeSensitivity();
    config.defaults.magnetometerSensitivity = 0.15f;
    static DeviceApplication app(mpu, merged, clock_, config, &storage);
    application = &app;
    startRadio(config.systemId);
}

void loop() {
    application->step();
    if (application->rebootRequested()) ESP.restart();
    if (espNow != nullptr) {
        espNowRadio.drain([](const MacAddress& mac, const uint8_t* data, size_t length, int8_t, bool broadcast) {
            espNow->received(mac, data, length, broadcast);
        });
        espNow->poll();
    }
    if (wifiPolicy != nullptr) serviceWifi();
}
