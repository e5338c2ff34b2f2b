// The ESP32 board firmware (Arduino framework, arduino-esp32 3.x on ESP-IDF 5): an InvenSense IMU
// on I²C, the device application, USB serial always and one radio link (LNK_RADIO: WiFi UDP,
// Bluetooth SPP on the ESP32 only, BLE UART or ESP-NOW), settings in NVS. Which radios the chip
// has comes from chip_radios.hpp, chosen per environment on the include path.
//
// Two FreeRTOS tasks, as the seed's firmware has them: estimation on core 1 (the application's
// loop: IMU, compensation, estimator, MAVLink; USB serial is written from here, it never blocks),
// radio telemetry on core 0 (next to the WiFi/Bluetooth stack), meeting in a CoreBridgeLink.
// Board pins and name come from the build environment (platformio.ini: STRAPDOWN_I2C_SDA / _SCL,
// STRAPDOWN_BOARD_NAME).
#include <Arduino.h>
#include <WiFi.h>
#include <Wire.h>
#include <freertos/FreeRTOS.h>
#include <freertos/task.h>

#include <cstdio>

#include "app/device_application.hpp"
#include "app/settings_store.hpp"
#include "comms/espnow_node_link.hpp"
#include "comms/merged_link.hpp"
#include "comms/wifi_connection_policy.hpp"
#include "core/compensation.hpp"
#include "drivers/icm20948.hpp"
#include "drivers/mpu9250.hpp"
#include "platform/esp32/ble_uart_link.hpp"
#include "platform/esp32/core_bridge_link.hpp"
#include "platform/esp32/esp32_clock.hpp"
#include "platform/esp32/espnow_radio.hpp"
#include "platform/esp32/nvs_storage.hpp"
#include "platform/esp32/udp_link.hpp"
#include "platform/esp32/usb_serial_link.hpp"
#include "platform/esp32/wire_bus.hpp"
#include "chip_radios.hpp"  // firmware/platform/esp32/chip/<classic_bt|ble_only>/, on the include path

using namespace strapdown;

namespace {

constexpr int kSda = STRAPDOWN_I2C_SDA, kScl = STRAPDOWN_I2C_SCL;
constexpr uint32_t kEstimationStack = 8192, kTelemetryStack = 8192;  // bytes (ESP-IDF counts bytes)
// Estimation on the application core, radio next to the protocol stack (core 0); the single-core
// ESP32-C3 runs both on core 0.
constexpr BaseType_t kEstimationCore = portNUM_PROCESSORS > 1 ? 1 : 0, kTelemetryCore = 0;

Esp32Clock clock_;
NvsStorage storage;
WireBus bus(Wire);
UsbSerialLink usb(Serial);
CoreBridgeLink bridge;  // core 1 (application) ↔ core 0 (radio)
MergedLink merged(usb, bridge);
// The IMU is detected, not assumed: an ICM-20948 (WHO_AM_I 0xEA in bank 0), else the MPU family
// (an MPU-6050/6500 answers the MPU-9250's registers; its AK8963 is looked for, not assumed).
Icm20948 icm(bus, clock_);
Mpu9250 mpu(bus, clock_);
Imu* imu = nullptr;
const char* imuName = "no IMU found";
float accelerometerSensitivity = 9.80665f / 4096.0f, gyroscopeSensitivity = 3.14159265f / 180.0f / 32.8f;
DeviceApplication* application = nullptr;

void detectImu() {
    if (icm.begin() == InvensenseModel::Icm20948) {
        imu = &icm;
        imuName = icm.magnetometerPresent() ? "ICM-20948 + AK09916" : "ICM-20948 (no magnetometer)";
        accelerometerSensitivity = icm.accelerometerSensitivity();
        gyroscopeSensitivity = icm.gyroscopeSensitivity();
        return;
    }
    const InvensenseModel model = mpu.begin();
    imu = &mpu;  // even when nothing answered: the application reports the IMU unhealthy in SYS_STATUS
    imuName = modelName(model);
    accelerometerSensitivity = mpu.inertial().accelerometerSensitivity();
    gyroscopeSensitivity = mpu.inertial().gyroscopeSensitivity();
}

// Radio side (core 0).
UdpLink udp;
ClassicBluetoothLink spp;  // the SPP link on the ESP32, a link that never starts on the S3/C3
BleUartLink ble(clock_);
Esp32EspNowRadio espNowRadio;
EspNowNodeLink* espNow = nullptr;
Link* radio = nullptr;
WifiConnectionPolicy* wifiPolicy = nullptr;
DeviceSettings boot;  // the stored settings, read once at boot for what only applies then

StaticTask_t estimationTask, telemetryTask;
StackType_t estimationStack[kEstimationStack], telemetryStack[kTelemetryStack];

void estimation(void*) {
    for (;;) {
        if (!application->step()) vTaskDelay(1);  // nothing new: let the idle task run
        if (application->rebootRequested()) ESP.restart();
    }
}

void startWifi() {
    WiFi.mode(WIFI_AP_STA);  // the access point can stay up while the station is retried
    WiFi.setSleep(false);    // modem sleep adds up to 100 ms of latency
    static WifiConnectionPolicy policy(boot.radio.wifiSsid[0] != '\0');
    wifiPolicy = &policy;
}

void serviceWifi() {
    switch (wifiPolicy->update(clock_.microseconds(), WiFi.status() == WL_CONNECTED)) {
        case WifiAction::ConnectStation: WiFi.begin(boot.radio.wifiSsid, boot.radio.wifiPassword); break;
        case WifiAction::StartAccessPoint: WiFi.softAP("strapdown", nullptr); break;
        case WifiAction::None: break;
    }
}

void telemetry(void*) {
    for (;;) {
        if (radio != nullptr) {
            bridge.pump(*radio);
            if (radio == &ble) ble.poll();
            if (espNow != nullptr) {
                espNowRadio.drain([](const MacAddress& mac, const uint8_t* data, size_t length, int8_t, bool broadcast) {
                    espNow->received(mac, data, length, broadcast);
                });
                espNow->poll();
            }
            if (wifiPolicy != nullptr && radio == &udp) serviceWifi();
        }
        vTaskDelay(1);
    }
}

void startRadio(uint8_t systemId) {  // systemId: what the ESP-NOW hello speaks as
    switch (RadioLink(boot.radio.radioLink)) {
        case RadioLink::WifiUdp: {
            startWifi();
            char host[16] = {};
            snprintf(host, sizeof host, "%u.%u.%u.%u", boot.radio.udpHost[0], boot.radio.udpHost[1], boot.radio.udpHost[2], boot.radio.udpHost[3]);
            const bool anyHost = (boot.radio.udpHost[0] | boot.radio.udpHost[1] | boot.radio.udpHost[2] | boot.radio.udpHost[3]) != 0;
            udp.begin(boot.udpPort, anyHost ? host : nullptr, boot.udpPort);
            radio = &udp;
            break;
        }
        case RadioLink::BluetoothSpp:
            if (spp.begin("strapdown")) radio = &spp;  // never on the S3/C3, whose application refuses the choice
            break;
        case RadioLink::BluetoothLe:
            ble.begin("strapdown");
            radio = &ble;
            break;
        case RadioLink::EspNow: {
            WiFi.mode(WIFI_STA);
            if (espNowRadio.begin(boot.radio.espNowEncrypted ? boot.radio.espNowKey : nullptr)) {
                static EspNowNodeLink link(espNowRadio, clock_, 1, 2000, systemId);
                espNow = &link;
                radio = espNow;
            }
            break;
        }
        case RadioLink::None:
            break;
    }
}

}  // namespace

void setup() {
    storage.begin();
    if (loadSettings(&storage, boot) != SettingsLoad::Loaded) boot = DeviceSettings();
    usb.begin(boot.serialBaud);
    bus.begin(kSda, kScl);
    detectImu();  // what it found is named in the version message and SYS_STATUS says whether it is healthy

    static DeviceConfig config;
    config.boardName = SD_TEXT(STRAPDOWN_BOARD_NAME);
    config.imuName = readOnlyText(imuName);
    config.radioLinks = kChipRadioLinks;
    config.nominalSamplePeriod = 1.0f / boot.sampleRateHz;
    // Nominal sensitivities of the driver's ranges (±8 g, ±1000 °/s, the AK8963's 0.15 µT/LSB):
    // the calibration, when stored, replaces them.
    config.defaults.accelerometerSensitivity = accelerometerSensitivity;
    config.defaults.gyroscopeSensitivity = gyroscopeSensitivity;
    config.defaults.magnetometerSensitivity = 0.15f;
    static DeviceApplication app(*imu, merged, clock_, config, &storage);
    application = &app;

    startRadio(config.systemId);
    xTaskCreateStaticPinnedToCore(estimation, "estimation", kEstimationStack, nullptr, 5, estimationStack,
                                  &estimationTask, kEstimationCore);
    xTaskCreateStaticPinnedToCore(telemetry, "telemetry", kTelemetryStack, nullptr, 4, telemetryStack,
                                  &telemetryTask, kTelemetryCore);
}

void loop() { vTaskDelay(portMAX_DELAY); }  // the tasks do the work
