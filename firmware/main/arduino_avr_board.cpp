// Entry point of the Arduino AVR boards (the Mega 2560, the Uno's and Nano's ATmega328P; README
// "Arduino AVR"): the device application over the board's USB serial (USART0), an MPU-6050 (6D)
// or MPU-9250 (9D: its AK8963 looked for, not assumed) on the TWI (I²C) bus, settings in the EEPROM. No Arduino core: avr-libc registers only, so the
// same file builds with avr-gcc alone (firmware/platform/avr/Makefile) and under PlatformIO (platformio.ini).
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/wdt.h>

#include <new>

#include "app/device_application.hpp"
#include "drivers/invensense_scales.hpp"
#include "drivers/mpu9250.hpp"
#include "platform/avr/avr_clock.hpp"
#include "platform/avr/avr_eeprom_storage.hpp"
#include "platform/avr/avr_twi_bus.hpp"
#include "platform/avr/avr_uart_link.hpp"

using namespace strapdown;

// The link's default: 1 Mbaud is exact at 16 MHz in double-speed mode (UBRR 1, 0 % error,
// ATmega328P datasheet, "Examples of Baud Rate Setting", 16 MHz) and carries the default streams at
// the AVR's estimator rate; 921600 (the setting's default elsewhere) is 8.5 % off at 16 MHz.
#ifndef STRAPDOWN_AVR_BAUD
#define STRAPDOWN_AVR_BAUD 1000000UL
#endif
// The sample rate the AVR can keep with its estimator (float in software: see README, "AVR").
#ifndef STRAPDOWN_AVR_RATE_HZ
#define STRAPDOWN_AVR_RATE_HZ 25
#endif

// After a watchdog reset the watchdog stays on (WDRF overrides WDE, ATmega328P datasheet, "Watchdog
// Timer"): switch it off before anything else, or the board would reset again 15 ms later.
extern "C" void disableWatchdogAtBoot() __attribute__((naked, used, section(".init3")));
extern "C" void disableWatchdogAtBoot() {
    MCUSR = 0;
    wdt_disable();
}

// Stack painting: the free RAM above the static data gets a known pattern before anything runs
// (.init1 comes before the stack is used), so a debugger on a real board can read how deep the
// stack went: the bytes from _end up that still hold 0xA5 were never used. (The simulator traces
// the stack pointer itself.)
extern "C" uint8_t _end;
extern "C" uint8_t __stack;
extern "C" void paintStack() __attribute__((naked, used, section(".init1")));
extern "C" void paintStack() {
    for (uint8_t* p = &_end; p <= &__stack; ++p) *p = 0xA5;
}

namespace {

AvrClock g_clock;
AvrUartLink g_link;
AvrEepromStorage g_storage;
AvrTwiBus g_bus(g_clock);
// The IMU driver with its default settings (constexpr constructors: initialised with the static
// data, not by a constructor's stores at boot), its sample rate set at boot from the stored settings.
Mpu9250 g_imu(g_bus, g_clock);
// The application is built at boot (it needs the stored settings first) but lives in static
// storage, so avr-size counts it and the stack holds only the loop's frames.
alignas(DeviceApplication) uint8_t g_appStorage[sizeof(DeviceApplication)];

[[noreturn]] void reboot() {
    // MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN: a real reset (peripherals and sensor start afresh), by
    // the watchdog, the only software reset the AVR has.
    cli();
    wdt_enable(WDTO_15MS);
    for (;;) {
    }
}

// Boot. The stack is what is left of the RAM above the static data (2.3 KB on the Mega), and
// the settings are large (a DeviceSettings and a DeviceConfig are ~450 bytes each, and loading one
// puts another copy on the stack): so the stored settings the board needs before the application
// exists (sample rate, baud rate) are read into the application's own storage, which is free until
// the application is built there, and the configuration lives on this function's frame, which
// the main loop reuses once it has returned.
__attribute__((noinline)) DeviceApplication* start() {
    static_assert(sizeof(DeviceSettings) <= sizeof(g_appStorage), "boot scratch too small");
    DeviceSettings* stored = new (g_appStorage) DeviceSettings;
    const bool valid = loadSettings(&g_storage, *stored) == SettingsLoad::Loaded;
    const uint32_t baud = g_link.begin(valid ? stored->serialBaud : STRAPDOWN_AVR_BAUD, STRAPDOWN_AVR_BAUD);
    float rate = valid ? stored->sampleRateHz : float(STRAPDOWN_AVR_RATE_HZ);
    if (rate > 1000.0f) rate = 1000.0f;  // the MPU-6050's largest output rate with the low-pass on

    g_bus.begin(400000UL);
    g_imu.setSampleRateHz(uint16_t(rate));
    g_imu.begin();  // absent or unknown: the application runs, SYS_STATUS reports the IMU unhealthy

    DeviceConfig config;
    config.systemId = 1;
    config.componentId = 1;
    config.channel = 0;
    config.nominalSamplePeriod = 1.0f / rate;
    config.linkIsUsbSerial = true;
    config.boardName = SD_TEXT("Arduino AVR");  // in flash, not RAM
    config.imuName = g_imu.magnetometerPresent() ? SD_TEXT("MPU-9250 (AK8963)") : SD_TEXT("MPU-6050 family");
    // AQUA-KF where the build carries it (the Mega, the 1284P), else what it runs (the Uno: the MEKF).
    config.defaults.estimator = EstimatorBank::resolve(uint8_t(EstimatorKind::AquaKalmanFilter));
    config.defaults.sampleRateHz = float(STRAPDOWN_AVR_RATE_HZ);
    config.defaults.serialBaud = baud;
    // The ranges the driver was given (what Mpu6050::accelerometerSensitivity() reads back): known
    // here, so the compiler works the sensitivities out, with no division at boot and no table of
    // the gyroscope's in RAM (avr-gcc keeps constant tables in .data).
    constexpr Mpu6050Settings kImuSettings;  // g_imu's
    config.defaults.accelerometerSensitivity = invensenseAccelerometerSensitivity(kImuSettings.accelRange);
    config.defaults.gyroscopeSensitivity = invensenseGyroscopeSensitivity(kImuSettings.gyroRange);
    config.defaults.magnetometerSensitivity = 0.15f;  // the AK8963's 0.15 µT/LSB (none on an MPU-6050)
    return new (g_appStorage) DeviceApplication(g_imu, g_link, g_clock, config, &g_storage);
}

}  // namespace

int main() {
    g_clock.begin();
    sei();
    DeviceApplication* app = start();
    for (;;) {
        app->step();
        if (app->rebootRequested()) {
            g_clock.delayMs(20);  // let the COMMAND_ACK leave the transmit ring (at ≥ 115200 baud)
            reboot();
        }
    }
}
