// MAVLink's checksum on the AVR: its crc_accumulate (checksum.h, CRC-16/MCRF4XX: reflected
// polynomial 0x8408, initial value 0xFFFF) is bit for bit avr-libc's _crc_ccitt_update
// (util/crc16.h: "Polynomial: x^16 + x^12 + x^5 + 1 (0x8408), Initial value: 0xffff", the same
// three xors of the byte shifted by 4, 3 and 8), which avr-libc writes in a dozen instructions. The
// C form costs the Mega ~65 cycles a byte, and every byte sent or received goes through it (10,400
// cycles per sample with the default streams at 100 Hz, measured in simavr). Included before
// MAVLink's headers (-include, Makefile and pio_prebuild.py): checksum.h keeps ours when
// HAVE_CRC_ACCUMULATE is defined.
#pragma once

#include <stdint.h>
#include <util/crc16.h>

#define HAVE_CRC_ACCUMULATE
// Inlined where it is used (the link-time optimiser otherwise makes one out-of-line copy: a call
// and a return per byte).
__attribute__((always_inline)) static inline void crc_accumulate(uint8_t data, uint16_t* crcAccum) {
    uint16_t crc = *crcAccum;
    // avr-libc's _crc_ccitt_update (util/crc16.h), its instructions as they are
    __asm__ __volatile__(
        "eor    %A0,%1"          "\n\t"
        "mov    __tmp_reg__,%A0" "\n\t"
        "swap   %A0"             "\n\t"
        "andi   %A0,0xf0"        "\n\t"
        "eor    %A0,__tmp_reg__" "\n\t"
        "mov    __tmp_reg__,%B0" "\n\t"
        "mov    %B0,%A0"         "\n\t"
        "swap   %A0"             "\n\t"
        "andi   %A0,0x0f"        "\n\t"
        "eor    __tmp_reg__,%A0" "\n\t"
        "lsr    %A0"             "\n\t"
        "eor    %B0,%A0"         "\n\t"
        "eor    %A0,%B0"         "\n\t"
        "lsl    %A0"             "\n\t"
        "lsl    %A0"             "\n\t"
        "lsl    %A0"             "\n\t"
        "eor    %A0,__tmp_reg__"
        : "=d" (crc)
        : "r" (data), "0" (crc)
        : "r0");
    *crcAccum = crc;
}
