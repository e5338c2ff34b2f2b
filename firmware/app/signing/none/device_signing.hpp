// Builds without message signing: the ATmega328P (Arduino Uno, Nano), whose 32 KB of flash and
// 2 KB of RAM do not hold MAVLink's SHA-256 (3.5 KB of code, its 256-byte table and the signing
// state's 200 bytes) beside the application and the MEKF. Its one link is USB serial, which needs
// physical access to the board. SETUP_SIGNING is answered with a STATUSTEXT saying so; frames
// are sent unsigned (README "Arduino AVR"). The same interface as ../mavlink/device_signing.hpp.
#pragma once

#include <cstdint>

#include "app/device_settings.hpp"
#include "app/message_signing.hpp"  // SigningSetup

namespace strapdown {

class DeviceSigning {
public:
    static constexpr bool kAvailable = false;

    static bool enabled(const DeviceSettings&) { return false; }
    void apply(const DeviceSettings&, uint8_t, uint64_t) {}
    void advance(const DeviceSettings&, uint64_t) {}
    static SigningSetup setup(const mavlink_setup_signing_t&, bool, DeviceSettings&) { return SigningSetup::Refused; }
    void keepTimestamp(DeviceSettings&) const {}  // DeviceSettings has no signing fields here
    uint64_t timestamp() const { return 0; }
    uint32_t refusedFrames() const { return 0; }
};

}  // namespace strapdown
