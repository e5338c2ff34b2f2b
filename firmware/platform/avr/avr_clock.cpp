#include "platform/avr/avr_clock.hpp"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/delay.h>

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

namespace {
// The cycle count times 2^16, read atomically: its eight bytes are 0, 0, Timer1 (TCNT1L, TCNT1H),
// then the four of the overflow count. Placed so, the count needs no left shift: every 64-bit shift
// is a libgcc routine on the AVR, even by 16 (__ashldi3, 50 bytes, and the compiler's code around
// it: 116 bytes for cycles() in C), while the right shifts below (__lshrdi3) move whole bytes before
// bits. In assembly because avr-gcc puts a 64-bit value together from its halves through a stack
// frame. The result is returned where the avr-gcc ABI returns a uint64_t: r18 (lowest) to r25.
[[gnu::naked, gnu::noinline]] uint64_t cyclesTimes65536() {
    asm volatile(
        "in r26, __SREG__\n\t"
        "cli\n\t"
        "lds r20, %[timerLow]\n\t"   // the low byte first: it latches the high one (datasheet, "Accessing 16-bit Registers")
        "lds r21, %[timerLow]+1\n\t"
        "lds r22, %[overflows]\n\t"
        "lds r23, %[overflows]+1\n\t"
        "lds r24, %[overflows]+2\n\t"
        "lds r25, %[overflows]+3\n\t"
        // An overflow that happened after interrupts were masked is still pending in TOV1: if the
        // counter already wrapped (below half), count it here (the ISR counts it once interrupts return).
        "sbis %[flags], %[overflowFlag]\n\t"
        "rjmp 1f\n\t"
        "sbrc r21, 7\n\t"
        "rjmp 1f\n\t"
        "subi r22, 0xFF\n\t"
        "sbci r23, 0xFF\n\t"
        "sbci r24, 0xFF\n\t"
        "sbci r25, 0xFF\n"
        "1:\n\t"
        "out __SREG__, r26\n\t"
        "ldi r18, 0\n\t"
        "ldi r19, 0\n\t"
        "ret\n\t" ::[timerLow] "i"(&TCNT1L),
        [overflows] "i"(&g_timer1Overflows), [flags] "I"(_SFR_IO_ADDR(TIFR1)), [overflowFlag] "I"(TOV1));
}
}  // namespace

uint64_t AvrClock::cycles() const { return cyclesTimes65536() >> 16; }

static_assert(F_CPU == 16000000UL, "AvrClock's microseconds and nanoseconds are written for 16 MHz (one cycle: 62.5 ns)");
uint64_t AvrClock::microseconds() const { return cyclesTimes65536() >> 20; }  // 16 cycles a microsecond

// At 16 MHz a cycle is 62.5 ns: the count C times 64 less C + floor(C/2), shifts, additions and
// subtractions, not a 64-bit multiplication (libgcc's __muldi3, 162 bytes on the AVR). An odd count
// comes out half a nanosecond above its exact time rather than below: differences of two readings
// (the estimator's execution time) are what is read of it. In assembly: in C the 64-bit shifts and
// subtractions were libgcc calls with their argument moves (178 bytes with __subdi3, used nowhere
// else); here C (48 bits) is in r20-r25 as cyclesTimes65536 returns it, its r18 and r19 zero.
//   H = C >> 1                    r26 r27 r30 r31 r16 r17
//   D = C + H (49 bits)           r26 r27 r30 r31 r16 r17 r0
//   64 C = (C << 8) >> 2          r18 .. r24 (r18 = 0, r19 .. r24 = C's bytes), then two right shifts
//   result = 64 C − D             r18 .. r24, r25 = 0 (62.5 C < 2^54)
// r16 and r17 are the callee's to keep (avr-gcc ABI): saved around their use.
namespace {
[[gnu::naked, gnu::noinline]] uint64_t nanosecondsNow() {
    asm volatile(
        "call %x[cycles]\n\t"
        "push r16\n\t"
        "push r17\n\t"
        "movw r26, r20\n\t"
        "movw r30, r22\n\t"
        "movw r16, r24\n\t"
        "lsr r17\n\t"
        "ror r16\n\t"
        "ror r31\n\t"
        "ror r30\n\t"
        "ror r27\n\t"
        "ror r26\n\t"
        "mov r0, __zero_reg__\n\t"
        "add r26, r20\n\t"
        "adc r27, r21\n\t"
        "adc r30, r22\n\t"
        "adc r31, r23\n\t"
        "adc r16, r24\n\t"
        "adc r17, r25\n\t"
        "adc r0, __zero_reg__\n\t"
        "mov r19, r20\n\t"
        "mov r20, r21\n\t"
        "mov r21, r22\n\t"
        "mov r22, r23\n\t"
        "mov r23, r24\n\t"
        "mov r24, r25\n\t"
        "lsr r24\n\t"
        "ror r23\n\t"
        "ror r22\n\t"
        "ror r21\n\t"
        "ror r20\n\t"
        "ror r19\n\t"
        "ror r18\n\t"
        "lsr r24\n\t"
        "ror r23\n\t"
        "ror r22\n\t"
        "ror r21\n\t"
        "ror r20\n\t"
        "ror r19\n\t"
        "ror r18\n\t"
        "sub r18, r26\n\t"
        "sbc r19, r27\n\t"
        "sbc r20, r30\n\t"
        "sbc r21, r31\n\t"
        "sbc r22, r16\n\t"
        "sbc r23, r17\n\t"
        "sbc r24, r0\n\t"
        "ldi r25, 0\n\t"
        "pop r17\n\t"
        "pop r16\n\t"
        "ret\n\t" ::[cycles] "i"(cyclesTimes65536));
}
}  // namespace
uint64_t AvrClock::nanoseconds() const { return nanosecondsNow(); }
// A millisecond at a time in avr-libc's cycle-counted loop (_delay_ms, inlined: a few instructions)
// rather than by reading the clock (148 bytes with the 64-bit reads): interrupts that come during
// the wait add their time, so it lasts at least `ms`, which is what every caller asks (a sensor's
// reset and start-up times, a frame's time to leave the transmit ring).
void AvrClock::delayMs(uint32_t ms) const {
    for (; ms != 0; --ms) _delay_ms(1);
}

}  // namespace strapdown
