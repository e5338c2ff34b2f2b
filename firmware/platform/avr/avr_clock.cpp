#include "platform/avr/avr_clock.hpp"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

namespace {
volatile uint32_t g_timer1Overflows = 0;  // 65536 cycles each (4.096 ms at 16 MHz)
}

// ++g_timer1Overflows, a byte at a time with one register (inc sets Z when a byte wraps): the
// compiler's version pushed eight registers, which an interrupt puts on top of the deepest stack
// path (the RAM budget of the ATmega328P counts them).
ISR(TIMER1_OVF_vect, ISR_NAKED) {
    asm volatile(
        "push r24\n\t"
        "in r24, __SREG__\n\t"
        "push r24\n\t"
        "lds r24, %[count]\n\t"
        "inc r24\n\t"
        "sts %[count], r24\n\t"
        "brne 1f\n\t"
        "lds r24, %[count]+1\n\t"
        "inc r24\n\t"
        "sts %[count]+1, r24\n\t"
        "brne 1f\n\t"
        "lds r24, %[count]+2\n\t"
        "inc r24\n\t"
        "sts %[count]+2, r24\n\t"
        "brne 1f\n\t"
        "lds r24, %[count]+3\n\t"
        "inc r24\n\t"
        "sts %[count]+3, r24\n"
        "1:\n\t"
        "pop r24\n\t"
        "out __SREG__, r24\n\t"
        "pop r24\n\t"
        "reti\n\t" ::[count] "i"(&g_timer1Overflows));
}

namespace strapdown {

void AvrClock::begin() {
    TCCR1A = 0;             // normal mode: count up to 0xFFFF and overflow (WGM13:0 = 0)
    TCCR1B = _BV(CS10);     // CS12:0 = 001: clk_I/O, no prescaling (datasheet, TCCR1B "Clock Select Bit Description")
    TCNT1 = 0;
    TIFR1 = _BV(TOV1);      // clear a stale overflow flag (written one clears it)
    TIMSK1 = _BV(TOIE1);    // overflow interrupt
}

uint64_t AvrClock::cycles() const {
    uint32_t high;
    uint16_t low;
    ATOMIC_BLOCK(ATOMIC_RESTORESTATE) {
        low = TCNT1;
        high = g_timer1Overflows;
        // An overflow that happened after interrupts were masked is still pending in TOV1: if the
        // counter already wrapped, count it here (the ISR will count it once interrupts return).
        if ((TIFR1 & _BV(TOV1)) && low < 0x8000u) ++high;
    }
    return (uint64_t(high) << 16) | low;
}

uint64_t AvrClock::microseconds() const { return cycles() / (F_CPU / 1000000UL); }

// At 16 MHz a cycle is 62.5 ns = 64 − 1 − 1/2: shifts and subtractions, not a 64-bit multiplication,
// which is libgcc's __muldi3 (162 bytes on the AVR, used nowhere else; the ATmega328P's flash). An
// odd count comes out half a nanosecond above its exact time rather than below: differences of two
// readings (the estimator's execution time) are what is read of it.
static_assert(F_CPU == 16000000UL, "AvrClock::nanoseconds is written for 16 MHz (one cycle: 62.5 ns)");
uint64_t AvrClock::nanoseconds() const {
    const uint64_t count = cycles();
    return (count << 6) - count - (count >> 1);
}

// On the low 32 bits of the count, compared by their difference (they wrap every 268 s: a wait of
// up to 268,000 ms is exact): no 64-bit multiplication (libgcc's __umulsidi3, 78 bytes on the AVR).
void AvrClock::delayMs(uint32_t ms) const {
    const uint32_t start = uint32_t(cycles());
    const uint32_t wait = ms * (F_CPU / 1000UL);
    while (uint32_t(cycles()) - start < wait) {
    }
}

}  // namespace strapdown
