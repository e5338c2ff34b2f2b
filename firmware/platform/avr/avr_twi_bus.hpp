// The I²C bus of an AVR, its TWI module, as the RegisterBus the IMU drivers use. Master only,
// polled, every wait bounded, so a missing or stuck sensor gives an error, never a hang
// (ATmega328P datasheet, "2-wire Serial Interface"; the same TWI registers on the ATmega2560).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "platform/avr/avr_clock.hpp"
#include "ports/register_bus.hpp"

namespace strapdown {

class AvrTwiBus final : public RegisterBus {
public:
    // constexpr: the board's bus (a global) is then initialised with the static data (its 4 bytes
    // in .data's image), not by a constructor run at boot — which was the program's last one, and
    // with it went avr-libc's __do_global_ctors (44 bytes of flash on the ATmega328P).
    constexpr explicit AvrTwiBus(const AvrClock& clock) : clock_(clock) {}
    // SCL frequency; 400 kHz is the MPU-6050's fast mode (Product Specification rev 3.4, I2C timing).
    void begin(uint32_t sclHz);
    BusStatus read(uint8_t device, uint8_t reg, uint8_t* data, size_t length) override;
    BusStatus write(uint8_t device, uint8_t reg, uint8_t value) override;
    void delayMs(uint32_t ms) override { clock_.delayMs(ms); }

private:
    const AvrClock& clock_;
};

}  // namespace strapdown
