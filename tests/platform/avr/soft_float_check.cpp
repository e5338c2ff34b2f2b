// The check of the AVR's own soft-float routines (firmware/platform/avr/soft_float_*.S), run in
// simavr by tests/platform/avr/test_soft_float.py. Each routine of soft_float_*.S (linked with all
// of the Makefile's SOFT_FLOAT_ALL wraps, whichever a chip's board links) is called side by
// side with avr-libc's, __wrap___X against __real___X, on operand pairs of every class; their
// results must have the same bits (or both be a NaN). A hash of our results goes to the host, which
// draws the same pairs from the same generator and hashes its own IEEE binary32 results: avr-libc
// is not the only oracle. One JSON line per routine on USART0 at 1 Mbaud, then sleep with
// interrupts off (simavr then stops by itself), as firmware/main/arduino_avr_bench.cpp does.
#include <avr/interrupt.h>
#include <avr/io.h>
#include <avr/sleep.h>

#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "platform/avr/avr_clock.hpp"
#include "platform/avr/avr_uart_link.hpp"

// With -Wl,--wrap=__X, __wrap___X is the routine of soft_float_*.S and __real___X avr-libc's.
extern "C" {
float __wrap___mulsf3(float, float);
float __real___mulsf3(float, float);
float __wrap___addsf3(float, float);
float __real___addsf3(float, float);
float __wrap___subsf3(float, float);
float __real___subsf3(float, float);
}

using namespace strapdown;

namespace {
AvrClock g_clock;
AvrUartLink g_link;

// The number of operand pairs per routine (the Makefile's SOFT_FLOAT_CHECK_PAIRS for the chip).
constexpr uint32_t kPairs = STRAPDOWN_CHECK_PAIRS;
// Pairs of normal operands on the common path timed with Timer1, per routine (informative only).
constexpr uint16_t kTimedPairs = 256;
constexpr uint8_t kKeptMismatches = 3;

void print(const char* text) {
    size_t n = strlen(text);
    size_t sent = 0;
    while (sent < n) sent += g_link.write(reinterpret_cast<const uint8_t*>(text) + sent, n - sent);
}

uint32_t bitsOf(float x) {
    uint32_t bits;
    memcpy(&bits, &x, sizeof bits);
    return bits;
}

float floatOf(uint32_t bits) {
    float x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

bool isNan(uint32_t bits) { return (bits & 0x7fffffffUL) > 0x7f800000UL; }

// Marsaglia's xorshift32 ("Xorshift RNGs", J. Stat. Softw. 8(14), 2003: x ^= x << 13, x ^= x >> 17,
// x ^= x << 5): simple to reproduce on the host, which redraws the same sequence. In assembly:
// avr-gcc's -Os shifts a 32-bit value one bit per loop turn (~420 cycles a word, five times the
// multiplication checked); whole bytes moved and the rest shifted in place take ~60.
struct Xorshift32 {
    uint32_t state;
    [[gnu::always_inline]] uint32_t next() {
        uint32_t t;
        asm("mov %B[t], %A[x]\n\t"  // x << 13 = (x << 8) << 5: t's top three bytes from x's low three
            "mov %C[t], %B[x]\n\t"
            "mov %D[t], %C[x]\n\t"
            "lsl %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "lsl %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "lsl %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "lsl %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "lsl %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "eor %B[x], %B[t]\n\t"
            "eor %C[x], %C[t]\n\t"
            "eor %D[x], %D[t]\n\t"
            "mov %A[t], %C[x]\n\t"  // x >> 17 = (x >> 16) >> 1: t's low two bytes from x's high two
            "mov %B[t], %D[x]\n\t"
            "lsr %B[t]\n\tror %A[t]\n\t"
            "eor %A[x], %A[t]\n\t"
            "eor %B[x], %B[t]\n\t"
            "movw %A[t], %A[x]\n\t"  // x << 5
            "movw %C[t], %C[x]\n\t"
            "lsl %A[t]\n\trol %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "lsl %A[t]\n\trol %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "lsl %A[t]\n\trol %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "lsl %A[t]\n\trol %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "lsl %A[t]\n\trol %B[t]\n\trol %C[t]\n\trol %D[t]\n\t"
            "eor %A[x], %A[t]\n\t"
            "eor %B[x], %B[t]\n\t"
            "eor %C[x], %C[t]\n\t"
            "eor %D[x], %D[t]"
            : [x] "+r"(state), [t] "=&r"(t));
        return state;
    }
};

// The generator's words are decoded by bit fields, each described here as bits of the word (as the
// host's decoder, tests/platform/avr/test_soft_float.py, reads them), and taken out of whole bytes:
// avr-gcc shifts a 32-bit value one bit per loop turn, 5 cycles a bit, and a shift by 23 costs more
// than the multiplication being checked.
uint8_t byte0(uint32_t w) { return uint8_t(w); }
uint8_t byte1(uint32_t w) { return uint8_t(w >> 8); }
uint8_t byte2(uint32_t w) { return uint8_t(w >> 16); }
uint8_t byte3(uint32_t w) { return uint8_t(w >> 24); }

union Word {
    uint32_t word;
    uint8_t bytes[4];  // avr-gcc's uint32_t is little-endian: bytes[0] the lowest
};

// A value in [0, n) from 16 random bits, by a multiplication instead of a division (the AVR has
// no divider: a 32-bit modulo is a ~600-cycle libgcc call).
uint16_t below(uint16_t random16, uint16_t n) { return uint16_t((uint32_t(random16) * n) >> 16); }

// The float of `signWord`'s bit 31, the biased exponent and the significand's 23 bits.
uint32_t pack(uint32_t signWord, uint8_t exponent, uint32_t significand) {
    Word packed{significand & 0x7fffffUL};
    packed.bytes[2] |= uint8_t(exponent << 7);
    packed.bytes[3] = uint8_t((byte3(signWord) & 0x80) | (exponent >> 1));
    return packed.word;
}

// 1 << k, its byte chosen and a bit shifted within it.
uint32_t singleBit(uint8_t k) {
    Word bit{0};
    bit.bytes[k >> 3] = uint8_t(1u << (k & 7));
    return bit.word;
}

// A significand of a special pattern, chosen by the word's bits 23-25, with k from bits 26-30 (a
// bit position 0-22) where the pattern has one: those where rounding carries through every bit (all
// ones), or where a product or sum falls exactly half-way between two floats (few bits set). Bits
// 0-22 are the random significand, bit 31 is left for the sign.
uint32_t specialSignificand(uint32_t word) {
    const uint8_t field = uint8_t((byte3(word) << 1) | (byte2(word) >> 7));  // bits 23-30
    const uint32_t bit = singleBit(uint8_t(((field >> 3) * 23) >> 5));
    switch (field & 7) {
    case 0: return 0x7fffffUL;              // all ones
    case 1: return 0;                       // none: a power of two
    case 2: return 0x400000UL;              // the top bit alone: 1.5
    case 3: return bit;                     // a single bit
    case 4: return 0x7fffffUL ^ bit;        // all ones but one
    case 5: return bit - 1;                 // the low k bits
    case 6: return 0x7fffffUL ^ (bit - 1);  // the high 23 - k bits
    default: return word & 0x7fffffUL;      // random
    }
}

// Operands every routine has a case for: signed zeros, infinities, NaNs (quiet and signalling),
// the smallest and largest subnormals, the smallest normal, the largest finite, ±1.
const uint32_t kSpecialOperands[16] = {
    0x00000000UL, 0x80000000UL, 0x7f800000UL, 0xff800000UL, 0x7fc00000UL, 0xffc00000UL, 0x00000001UL, 0x807fffffUL,
    0x007fffffUL, 0x00800000UL, 0x80800000UL, 0x7f7fffffUL, 0xff7fffffUL, 0x3f800000UL, 0xbf800000UL, 0x7f800001UL,
};

enum class Kind : uint8_t { multiplication, addition, subtraction };

// An exponent difference 0-30 from two 5-bit values (their product over 32: small ones the most
// frequent): an addition's alignment shift, up to and past the significand's 24 bits.
uint8_t exponentDifference(uint8_t x, uint8_t y) { return uint8_t((uint16_t(x & 31) * (y & 31)) >> 5); }

// A second exponent d away from the first, within the normal range 1-254.
uint8_t apart(uint8_t exponent, uint8_t difference) {
    return exponent > difference ? exponent - difference : exponent + difference;
}

// One operand pair from four words of the generator, w0-w3; the host's generator decodes the same
// words the same way, and its comments name these classes (a)-(d) too. w0's bits 0-1 choose the
// class, which is returned (0-3); w1 and w2 give a's and b's signs (bit 31) and significands.
uint8_t drawPair(Xorshift32& random, Kind kind, uint32_t& a, uint32_t& b) {
    const uint32_t w0 = random.next(), w1 = random.next(), w2 = random.next(), w3 = random.next();
    const uint8_t flags = byte0(w0);
    const bool special = flags & 0x08;  // bit 3: (b)'s significands of special patterns, not random
    switch (flags & 3) {
    case 0:  // (a) any 32 bits: every exponent, so zeros, subnormals, infinities and NaNs too
        a = w1;
        b = w2;
        break;
    case 1: {  // (b) exponents at the edges of the routines' common paths
        const uint32_t ma = special ? specialSignificand(w1) : w1, mb = special ? specialSignificand(w2) : w2;
        if (kind == Kind::multiplication) {
            // Ea + Eb within 6 of 128 (bit 2 clear) or of 380 (set), the offset from bits 16-31,
            // Ea from w3's bits 0-15: products at the edge of underflow or of overflow, where the
            // fast path hands over to avr-libc (it keeps 128 <= Ea + Eb <= 380).
            const int16_t sum = int16_t((flags & 0x04) ? 380 : 128) + int16_t(below(uint16_t(w0 >> 16), 13)) - 6;
            const int16_t lowest = sum - 254 > 1 ? sum - 254 : 1, highest = sum - 1 < 254 ? sum - 1 : 254;
            const uint8_t ea = uint8_t(lowest + int16_t(below(uint16_t(w3), uint16_t(highest - lowest + 1))));
            a = pack(w1, ea, ma);
            b = pack(w2, uint8_t(sum - ea), mb);
        } else {
            // Exponent differences 0-30 (bits 8-12 times bits 19-23) with random signs, the larger
            // exponent on either side (bit 7 swaps); half of them (bit 2) at the ends of the range,
            // 1-8 or 247-254 (bit 6; the offset from bits 16-18): subnormal and infinite sums; else
            // Ea from w3's bits 0-15.
            const uint8_t edge = byte2(w0) & 7;
            const uint8_t ea = (flags & 0x04) ? ((flags & 0x40) ? 254 - edge : 1 + edge) : 1 + below(uint16_t(w3), 254);
            const uint8_t eb = apart(ea, exponentDifference(byte1(w0), byte2(w0) >> 3));
            a = pack(w1, ea, ma);
            b = pack(w2, eb, mb);
            if (flags & 0x80) {
                const uint32_t t = a;
                a = b;
                b = t;
            }
            // A quarter of them (bits 4-5 both clear) nearly cancel: b = -a for a sum, a for a
            // difference, plus -3 to 3 ulps (from bits 24-31).
            if ((flags & 0x30) == 0) {
                const int8_t ulps = int8_t((uint16_t(byte3(w0)) * 7) >> 8) - 3;
                b = (kind == Kind::addition ? a ^ 0x80000000UL : a) + uint32_t(int32_t(ulps));
            }
        }
        break;
    }
    case 2:  // (c) special significands with normal exponents: rounding carries and exact ties
        if (kind == Kind::multiplication) {
            // Ea and Eb 64-191 (w3's bits 0-6 and 8-14): products mostly on the common path.
            a = pack(w1, 64 + (byte0(w3) & 127), specialSignificand(w1));
            b = pack(w2, 64 + (byte1(w3) & 127), specialSignificand(w2));
        } else {
            // Ea from w3's bits 0-15, Eb 0-30 from it (bits 16-20 times bits 24-28).
            const uint8_t ea = 1 + below(uint16_t(w3), 254);
            a = pack(w1, ea, specialSignificand(w1));
            b = pack(w2, apart(ea, exponentDifference(byte2(w3), byte3(w3))), specialSignificand(w2));
        }
        break;
    default: {  // (d) one operand from the table (bits 2-5), the other random (bit 6: any 32 bits,
                // else w1 with an exponent of 64-191 from w2's bits 0-6); bit 7: the table's on a's side
        const uint32_t tabled = kSpecialOperands[(flags >> 2) & 15];
        const uint32_t other = (flags & 0x40) ? w1 : pack(w1, 64 + (byte0(w2) & 127), w1);
        a = (flags & 0x80) ? tabled : other;
        b = (flags & 0x80) ? other : tabled;
        break;
    }
    }
    return flags & 3;
}

// FNV-1a over 32-bit words (Fowler, Noll, Vo): hash = (hash ^ word) * 16777619 modulo 2^32, the
// product in assembly as hash * 0x93 + (hash << 8) + (hash << 24) (16777619 = 0x01000193): four
// MULs, ~25 cycles, where libgcc's __mulsi3 takes ~70 (four hashes a pair).
constexpr uint32_t kFnvOffset = 2166136261UL;
uint32_t fnv1a(uint32_t hash, uint32_t word) {
    const uint32_t h = hash ^ word;
    uint32_t product;
    uint8_t low;
    asm("ldi %[c], 0x93\n\t"
        "mul %A[h], %[c]\n\t"
        "movw %A[p], r0\n\t"  // p1:p0 = h0 c
        "mul %C[h], %[c]\n\t"
        "movw %C[p], r0\n\t"  // p3:p2 = h2 c
        "mul %B[h], %[c]\n\t"  // + h1 c << 8
        "add %B[p], r0\n\t"
        "adc %C[p], r1\n\t"
        "clr r1\n\t"  // eor leaves the carry as it is
        "adc %D[p], r1\n\t"
        "mul %D[h], %[c]\n\t"  // + h3 c << 24
        "add %D[p], r0\n\t"
        "add %B[p], %A[h]\n\t"  // + h << 8
        "adc %C[p], %B[h]\n\t"
        "adc %D[p], %C[h]\n\t"
        "add %D[p], %A[h]\n\t"  // + h << 24
        "clr r1"
        : [p] "=&r"(product), [c] "=&d"(low)
        : [h] "r"(h));
    return product;
}

using Routine = float (*)(float, float);

// The routine's own cycles over kTimedPairs calls, the cycles of the same call of a function that
// only returns taken off: interrupts masked, Timer1 (one tick a cycle) read around each call.
[[gnu::noinline]] float returnFirst(float a, float) { return a; }

[[gnu::noinline]] uint32_t timedCycles(Routine routine, uint32_t seed) {
    Xorshift32 random{seed};
    uint32_t total = 0;
    const uint8_t sreg = SREG;
    cli();
    for (uint16_t i = 0; i < kTimedPairs; ++i) {
        // Normal operands whose product and sum are normal: the common path.
        const uint32_t w = random.next(), v = random.next();
        const float a = floatOf(pack(w, 100 + (byte3(w) & 31), w)), b = floatOf(pack(v, 100 + (byte3(v) & 31), v));
        const uint16_t start = TCNT1;
        const volatile float result = routine(a, b);
        const uint16_t end = TCNT1;
        (void)result;
        total += uint16_t(end - start);
    }
    SREG = sreg;
    return total;
}

uint32_t cyclesPerCall(Routine routine, uint32_t seed) {
    const uint32_t overhead = timedCycles(returnFirst, seed);
    return (timedCycles(routine, seed) - overhead + kTimedPairs / 2) / kTimedPairs;
}

// What one routine's check found. Static, not on compare()'s stack: a frame as large as the report's
// line would make every access to the loop's spilled values a 6-cycle pointer adjustment.
struct Outcome {
    uint32_t mismatches;
    // Our results (those in the normal range, at infinity or NaN) hashed in order per class (a)-(d),
    // which tells where a difference is; the hash of all of them is the hash of the four (one hash
    // a result instead of two).
    uint32_t classHash[4];
    uint32_t hash;
    // Results below the normal range (zeros and subnormals) apart, in order: avr-libc's __mulsf3,
    // which every routine hands them to, rounds some subnormal products otherwise than IEEE does
    // (the test says which); the host compares these with IEEE's only where avr-libc agrees.
    uint32_t tinyResults;
    uint32_t tinyHash;
    uint32_t operandHash;  // of the operands: that the host drew the same pairs, told apart from different results
    uint32_t kept[kKeptMismatches][4];  // a, b, ours, theirs
};
Outcome g_outcome;

[[gnu::noinline]] void compare(Kind kind, Routine ours, Routine theirs, uint32_t seed) {
    Xorshift32 random{seed};
    Outcome& outcome = g_outcome;
    outcome.mismatches = 0;
    outcome.tinyResults = 0;
    outcome.tinyHash = kFnvOffset;
    uint32_t operandHash = kFnvOffset;
    for (uint8_t c = 0; c < 4; ++c) outcome.classHash[c] = kFnvOffset;
    for (uint32_t i = 0; i < kPairs; ++i) {
        uint32_t a, b;
        const uint8_t pairClass = drawPair(random, kind, a, b);
        operandHash = fnv1a(fnv1a(operandHash, a), b);
        const uint32_t mine = bitsOf(ours(floatOf(a), floatOf(b))), reference = bitsOf(theirs(floatOf(a), floatOf(b)));
        if (mine != reference && !(isNan(mine) && isNan(reference))) {
            if (outcome.mismatches < kKeptMismatches) {
                uint32_t* kept = outcome.kept[outcome.mismatches];
                kept[0] = a;
                kept[1] = b;
                kept[2] = mine;
                kept[3] = reference;
            }
            ++outcome.mismatches;
        }
        const uint32_t canonical = isNan(mine) ? 0x7fc00000UL : mine;  // NaNs' payloads are not compared
        if ((byte3(canonical) & 0x7f) == 0 && (byte2(canonical) & 0x80) == 0) {  // a biased exponent of 0
            ++outcome.tinyResults;
            outcome.tinyHash = fnv1a(outcome.tinyHash, canonical);
        } else {
            outcome.classHash[pairClass] = fnv1a(outcome.classHash[pairClass], canonical);
        }
    }
    outcome.hash = kFnvOffset;
    for (uint8_t c = 0; c < 4; ++c) outcome.hash = fnv1a(outcome.hash, outcome.classHash[c]);
    outcome.operandHash = operandHash;
}

void check(const char* name, Kind kind, Routine ours, Routine theirs, uint32_t seed) {
    compare(kind, ours, theirs, seed);
    const Outcome& outcome = g_outcome;
    char line[600];  // the longest line, three mismatches kept: ~530 characters
    int n = snprintf(line, sizeof line, "{\"op\": \"%s\", \"seed\": %lu, \"pairs\": %lu, \"mismatches\": %lu, \"first\": [", name,
                     (unsigned long)seed, (unsigned long)kPairs, (unsigned long)outcome.mismatches);
    for (uint8_t k = 0; k < kKeptMismatches && k < outcome.mismatches; ++k)
        n += snprintf(line + n, sizeof line - n, "%s[\"0x%08lx\", \"0x%08lx\", \"0x%08lx\", \"0x%08lx\"]", k ? ", " : "",
                      (unsigned long)outcome.kept[k][0], (unsigned long)outcome.kept[k][1], (unsigned long)outcome.kept[k][2],
                      (unsigned long)outcome.kept[k][3]);
    snprintf(line + n, sizeof line - n,
             "], \"operand_hash\": %lu, \"hash\": %lu, \"class_hashes\": [%lu, %lu, %lu, %lu], \"tiny_results\": %lu, "
             "\"tiny_hash\": %lu, \"timed_pairs\": %u, \"cycles_ours\": %lu, \"cycles_theirs\": %lu}\n",
             (unsigned long)outcome.operandHash, (unsigned long)outcome.hash, (unsigned long)outcome.classHash[0],
             (unsigned long)outcome.classHash[1], (unsigned long)outcome.classHash[2], (unsigned long)outcome.classHash[3],
             (unsigned long)outcome.tinyResults, (unsigned long)outcome.tinyHash, kTimedPairs, (unsigned long)cyclesPerCall(ours, seed), (unsigned long)cyclesPerCall(theirs, seed));
    print(line);
}
}  // namespace

int main() {
    g_clock.begin();
    sei();
    g_link.begin(1000000UL, 1000000UL);
    // A fixed seed per routine (any nonzero word): the host reads it from the line.
    check("mul", Kind::multiplication, __wrap___mulsf3, __real___mulsf3, 0x9e3779b9UL);
    check("add", Kind::addition, __wrap___addsf3, __real___addsf3, 0x7f4a7c15UL);
    check("sub", Kind::subtraction, __wrap___subsf3, __real___subsf3, 0x94d049bbUL);
    print("{\"done\": true}\n");
    g_clock.delayMs(5);  // the rest of the line leaves the ring (at 1 Mbaud: 10 µs a byte)
    cli();
    set_sleep_mode(SLEEP_MODE_PWR_DOWN);
    sleep_enable();
    sleep_cpu();
    for (;;) {
    }
}
