// Settings storage in the AVR's internal EEPROM (1 KB on the ATmega328P, 4 KB on the ATmega2560;
// 100 000 write/erase cycles per cell, datasheet "Features"). Writes go through
// avr-libc's eeprom_update_block, which skips cells that already hold the value.
#pragma once

#include <stddef.h>
#include <stdint.h>

#include "ports/storage.hpp"

namespace strapdown {

class AvrEepromStorage final : public Storage {
public:
    size_t capacity() const override;
    bool read(size_t offset, uint8_t* data, size_t length) override;
    bool write(size_t offset, const uint8_t* data, size_t length) override;
};

}  // namespace strapdown
