// The USB serial link of an Arduino AVR board: USART0, which the board's USB-serial bridge
// (ATmega16U2, CH340, FT232) carries to the PC. Interrupt-driven receive and transmit rings; the
// loop waits for the line only when it sends more than the transmit ring holds (ATmega328P
// datasheet, "USART0"; the same USART0 registers on the ATmega2560).
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "ports/link.hpp"

namespace strapdown {

class AvrUartLink final : public Link {
public:
    // Returns the baud rate actually set: the nearest the 16 MHz clock gives in double-speed mode
    // (U2X0), or `fallbackBaud` if that is more than 1.5 % off the request (the datasheet's
    // "Recommended Maximum Receiver Baud Rate Error for Double Speed Mode": ±1.5 % for 8N1).
    uint32_t begin(uint32_t baud, uint32_t fallbackBaud);
    // Waits while the line drains a full ring (bounded: a stalled transmitter makes it take fewer).
    size_t write(const uint8_t* data, size_t length) override;
    size_t read(uint8_t* buffer, size_t capacity) override;
};

}  // namespace strapdown
