// The device clock on an AVR: Timer/Counter1 counting CPU cycles (prescaler 1), extended to 64 bits
// by its overflow interrupt (ATmega328P datasheet, "16-bit Timer/Counter1 with PWM"; the same
// registers on the ATmega2560 and ATmega1284P). One tick is one CPU cycle, so the estimator's
// execution time comes out in cycles as well as in ns (62.5 ns per cycle at 16 MHz).
#pragma once

#include <stdint.h>

#include "ports/clock.hpp"

namespace strapdown {

class AvrClock final : public Clock {
public:
    // Starts Timer1 (normal mode, no prescaler) and its overflow interrupt; interrupts must be
    // enabled by the caller (sei) for the count to extend past 16 bits.
    void begin();
    uint64_t cycles() const;  // CPU cycles since begin()
    uint64_t microseconds() const override;
    uint64_t nanoseconds() const override;
    void delayMs(uint32_t ms) const;  // busy wait of at least `ms` (interrupts lengthen it)
};

}  // namespace strapdown
