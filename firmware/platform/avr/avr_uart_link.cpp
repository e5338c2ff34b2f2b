#include "platform/avr/avr_uart_link.hpp"

#include <avr/interrupt.h>
#include <avr/io.h>
#include <util/atomic.h>

// Ring sizes (powers of two), set by the build per board. Receive holds what the host sends during
// one loop pass (a PARAM_SET is 35 bytes, a COMMAND_LONG 45, 13 more when signed); a transmit ring
// smaller than a pass's frames costs waiting in write(), not frames (the Mega: 64 bytes, its RAM
// goes to the stack).
#ifndef STRAPDOWN_UART_RX_SIZE
#define STRAPDOWN_UART_RX_SIZE 64
#endif
#ifndef STRAPDOWN_UART_TX_SIZE
#define STRAPDOWN_UART_TX_SIZE 64
#endif

// The vector's name differs between the one-USART parts and those with four (iom328p.h, iom2560.h).
#if defined(USART0_RX_vect)
#define USART_RX_vect_NAME USART0_RX_vect
#define USART_UDRE_vect_NAME USART0_UDRE_vect
#else
#define USART_RX_vect_NAME USART_RX_vect
#define USART_UDRE_vect_NAME USART_UDRE_vect
#endif

namespace {
static_assert((STRAPDOWN_UART_RX_SIZE & (STRAPDOWN_UART_RX_SIZE - 1)) == 0, "RX ring size: a power of two");
static_assert((STRAPDOWN_UART_TX_SIZE & (STRAPDOWN_UART_TX_SIZE - 1)) == 0, "TX ring size: a power of two");
static_assert(STRAPDOWN_UART_RX_SIZE <= 256 && STRAPDOWN_UART_TX_SIZE <= 256, "ring indices are one byte");
// One-byte indices: the AVR reads and writes them in one instruction, so the ISR never sees half
// of an index the main loop is changing.
typedef uint8_t Index;
volatile uint8_t g_rx[STRAPDOWN_UART_RX_SIZE];
volatile uint8_t g_tx[STRAPDOWN_UART_TX_SIZE];
volatile Index g_rxHead = 0, g_rxTail = 0;  // head: written by the ISR; tail: by read()
volatile Index g_txHead = 0, g_txTail = 0;  // head: written by write(); tail: by the ISR
uint16_t g_pollsPerByte = 0;  // how long write() waits for one free slot: about two byte times
}  // namespace

// Written with the five registers it uses, as the transmit interrupt below: the compiler's version
// pushed nine (r0, r1, r18 among them), and an interrupt's pushes land on top of the deepest stack
// path, whatever it is (the ATmega328P's RAM budget counts them: 11 bytes there, now 7).
//   status = UCSR0A; byte = UDR0;
//   if (status & (FE0 | DOR0)) return;   // framing error or overrun: the frame's CRC will fail anyway
//   next = (head + 1) & (size - 1);
//   if (next == g_rxTail) return;        // full: dropped, MAVLink's CRC and sequence numbers say so
//   g_rx[head] = byte; g_rxHead = next;
ISR(USART_RX_vect_NAME, ISR_NAKED) {
    asm volatile(
        "push r24\n\t"
        "in r24, __SREG__\n\t"
        "push r24\n\t"
        "push r25\n\t"
        "push r30\n\t"
        "push r31\n\t"
        "lds r24, %[ucsra]\n\t"
        "lds r25, %[udr]\n\t"
        "andi r24, %[errors]\n\t"
        "brne 1f\n\t"
        "lds r30, %[head]\n\t"
        "mov r24, r30\n\t"
        "inc r24\n\t"
        "andi r24, %[mask]\n\t"
        "lds r31, %[tail]\n\t"
        "cp r24, r31\n\t"
        "breq 1f\n\t"
        "ldi r31, 0\n\t"
        "subi r30, lo8(-(%[ring]))\n\t"
        "sbci r31, hi8(-(%[ring]))\n\t"
        "st Z, r25\n\t"
        "sts %[head], r24\n"
        "1:\n\t"
        "pop r31\n\t"
        "pop r30\n\t"
        "pop r25\n\t"
        "pop r24\n\t"
        "out __SREG__, r24\n\t"
        "pop r24\n\t"
        "reti\n\t" ::[ucsra] "i"(&UCSR0A),
        [udr] "i"(&UDR0), [errors] "i"(_BV(FE0) | _BV(DOR0)), [head] "i"(&g_rxHead), [tail] "i"(&g_rxTail),
        [mask] "i"(STRAPDOWN_UART_RX_SIZE - 1), [ring] "i"(g_rx));
}

// One interrupt per byte sent (every frame's byte: ~16,000 a second with the Mega's default streams
// at 100 Hz), so it is written with the four registers it uses: the compiler's version saved eight
// (r0, r1, RAMPZ among them) and took ~73 cycles a byte, this one ~50 (~3,600 cycles a sample less).
//   if (tail == head) UCSR0B &= ~(1 << UDRIE0);   // empty: stop the data-register-empty interrupt
//   else { UDR0 = g_tx[tail]; g_txTail = (tail + 1) & (size - 1); }
ISR(USART_UDRE_vect_NAME, ISR_NAKED) {
    asm volatile(
        "push r24\n\t"
        "in r24, __SREG__\n\t"
        "push r24\n\t"
        "push r30\n\t"
        "push r31\n\t"
        "lds r30, %[tail]\n\t"
        "lds r24, %[head]\n\t"
        "cp r30, r24\n\t"
        "brne 1f\n\t"
        "lds r24, %[ucsrb]\n\t"
        "andi r24, %[noUdrie]\n\t"
        "sts %[ucsrb], r24\n\t"
        "rjmp 2f\n"
        "1:\n\t"
        "ldi r31, 0\n\t"
        "subi r30, lo8(-(%[ring]))\n\t"
        "sbci r31, hi8(-(%[ring]))\n\t"
        "ld r24, Z\n\t"
        "sts %[udr], r24\n\t"
        "lds r24, %[tail]\n\t"
        "inc r24\n\t"
        "andi r24, %[mask]\n\t"
        "sts %[tail], r24\n"
        "2:\n\t"
        "pop r31\n\t"
        "pop r30\n\t"
        "pop r24\n\t"
        "out __SREG__, r24\n\t"
        "pop r24\n\t"
        "reti\n\t" ::[tail] "i"(&g_txTail),
        [head] "i"(&g_txHead), [ring] "i"(g_tx), [ucsrb] "i"(&UCSR0B), [udr] "i"(&UDR0),
        [noUdrie] "i"(0xFF & ~_BV(UDRIE0)), [mask] "i"(STRAPDOWN_UART_TX_SIZE - 1));
}

namespace strapdown {

uint32_t AvrUartLink::begin(uint32_t baud, uint32_t fallbackBaud) {
    // Double speed: baud = F_CPU / (8 (UBRR + 1)) (datasheet, USART "Equations for Calculating Baud Rate Register Setting").
    uint32_t ubrr = (F_CPU / 8UL + baud / 2) / baud;
    if (ubrr == 0) ubrr = 1;
    uint32_t actual = F_CPU / (8UL * ubrr);
    const uint32_t error = actual > baud ? actual - baud : baud - actual;
    if (error * 1000u > baud * 15u || ubrr > 4096u) {  // > 1.5 %: the fallback, which the build makes exact
        ubrr = (F_CPU / 8UL + fallbackBaud / 2) / fallbackBaud;
        actual = F_CPU / (8UL * ubrr);
    }
    UBRR0 = uint16_t(ubrr - 1);
    UCSR0A = _BV(U2X0);
    UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);                 // 8 data bits, no parity, 1 stop bit
    UCSR0B = _BV(RXEN0) | _BV(TXEN0) | _BV(RXCIE0);     // receive interrupt; UDRIE0 when there is data
    // Two bytes' time (8N1: 20 bit times of 8 ubrr cycles each, 160 ubrr) in polls of the ring in
    // write(), about 24 cycles each (a pass of its outer loop): ~7 ubrr, without a division.
    g_pollsPerByte = ubrr > 0xFFFFu / 7u ? 0xFFFFu : uint16_t(ubrr * 7u);
    return actual;
}

// A full ring is waited for while the line drains it (as a UART does, a byte every 10 bit times):
// a burst larger than the ring (a parameter list sends 8 PARAM_VALUE, 296 bytes, per loop pass)
// costs the loop its transmission time instead of frames. If the ring does not move for about two
// byte times (the transmitter stopped), the rest is refused and the caller counts it.
// The bytes go in by runs as long as the ring's free room, which is read once per run (the ISR
// only ever adds room), and the head is published once per run: ~10 cycles a byte less than
// re-reading both volatile indices for every byte.
size_t AvrUartLink::write(const uint8_t* data, size_t length) {
    constexpr Index kMask = STRAPDOWN_UART_TX_SIZE - 1;
    const uint8_t* next = data;
    const uint8_t* const end = data + length;
    uint16_t polls = g_pollsPerByte;  // the wait left before a stalled ring refuses the rest
    while (next != end) {
        Index head = g_txHead;
        Index room = Index((g_txTail - head - 1) & kMask);
        if (room == 0) {  // full: the interrupt drains it; one poll per pass of this loop
            UCSR0B |= _BV(UDRIE0);
            if (polls-- == 0) break;  // stalled: refused
            continue;
        }
        polls = g_pollsPerByte;  // the ring moved
        do {
            g_tx[head] = *next++;
            head = Index((head + 1) & kMask);
        } while (--room != 0 && next != end);
        g_txHead = head;
    }
    if (next != data) UCSR0B |= _BV(UDRIE0);
    return size_t(next - data);
}

size_t AvrUartLink::read(uint8_t* buffer, size_t capacity) {
    size_t n = 0;
    while (n < capacity && g_rxTail != g_rxHead) {
        buffer[n++] = g_rx[g_rxTail];
        g_rxTail = Index((g_rxTail + 1) & (STRAPDOWN_UART_RX_SIZE - 1));
    }
    return n;
}

}  // namespace strapdown
