"""The AVR's own soft-float routines (firmware/platform/avr/soft_float_*.S; a board links those of
the Makefile's SOFT_FLOAT_LINK, the check all of them, SOFT_FLOAT_ALL) checked in simavr by tests/platform/avr/soft_float_check.cpp: each
routine against avr-libc's on the chip (their results' bits, pair by pair), and its results against
the host's IEEE binary32 arithmetic (numpy's float32, round to nearest even, with subnormals) through
a hash. The host redraws the program's operand pairs with the same generator (xorshift32 and the
same decoding, re-implemented here with numpy) and hashes its own results the same way: the host is
the independent oracle, avr-libc the one that says which pair went wrong."""

import json
import re
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "support"))

from avr_sim import BUILD, build, makefile_value, run_stdout  # noqa: E402

MCUS = ("atmega328p", "atmega2560")
# Where avr-libc's routine, which ours hands every case off its common path to, is not IEEE's: its
# results below the normal range are then compared with avr-libc's (the mismatch count) but not with
# the host's, and the test warns while they differ. Found by this test (1 of the 51,987 subnormal
# products of the ATmega328P's million pairs, class (b)): avr-libc rounds some subnormal products as
# if the bits shifted out below the subnormal's last place were zero, an exact tie where the
# product is above it, e.g. 0x9580001f * 0xa7800001 = 2^-132 (1 + 2^-18 + 31 * 2^-46), which is
# 2^17 + 1/2 + 31 * 2^-29 of the smallest subnormal: IEEE rounds up to 0x00020001, avr-libc returns
# 0x00020000 (to even). A sum or difference below the normal range is exact: no deviation there.
AVR_LIBC_TINY_RESULTS_NOT_IEEE = {"mul"}
# What the program's operations compute, for the routine each JSON line names.
HOST_OPERATIONS = {"mul": np.multiply, "add": np.add, "sub": np.subtract}
CANONICAL_NAN = 0x7FC00000
FNV_OFFSET, FNV_PRIME = 2166136261, 16777619
MASK32 = 0xFFFFFFFF
# Upper bounds for the simulation, from the program's measured pace on the ATmega328P (~1,010 cycles
# a multiplication pair: generator, two routines, hashes): simulated seconds and wall seconds (simavr
# runs ~65 M cycles/s here) per pair, with margin; the program stops by itself when done.
SIMULATED_SECONDS_PER_PAIR = 3000 / 16e6
WALL_SECONDS_PER_PAIR = 3000 / 20e6

# The program's table of special operands (kSpecialOperands): signed zeros, infinities, quiet NaNs,
# the smallest and largest subnormals, the smallest normal, the largest finite, ±1, a signalling NaN.
SPECIAL_OPERANDS = np.array([
    0x00000000, 0x80000000, 0x7F800000, 0xFF800000, 0x7FC00000, 0xFFC00000, 0x00000001, 0x807FFFFF,
    0x007FFFFF, 0x00800000, 0x80800000, 0x7F7FFFFF, 0xFF7FFFFF, 0x3F800000, 0xBF800000, 0x7F800001,
], dtype=np.uint32)


def xorshift32_step(x):
    """One step of Marsaglia's xorshift32 (13, 17, 5), on a uint32 array."""
    x = x ^ (x << np.uint32(13))
    x = x ^ (x >> np.uint32(17))
    return x ^ (x << np.uint32(5))


def xorshift32_scalar(seed, count):
    """The generator's first `count` words, one at a time as the AVR draws them."""
    words, x = [], seed
    for _ in range(count):
        x ^= (x << 13) & MASK32
        x ^= x >> 17
        x ^= (x << 5) & MASK32
        words.append(x)
    return np.array(words, dtype=np.uint32)


def _apply_linear(images, x):
    """The GF(2)-linear map whose image of bit i is images[i], applied to each word of x."""
    y = np.zeros_like(x)
    for i in range(32):
        y ^= np.where((x >> np.uint32(i)) & np.uint32(1), images[i], np.uint32(0))
    return y


def xorshift32_words(seed, count, columns=1024):
    """The same words as xorshift32_scalar, vectorised: xorshift32 is linear over GF(2), so the
    state `rows` steps ahead is a fixed linear map of the state (its images of the 32 bits, found
    by stepping the 32 unit words); the sequence is cut into `columns` runs of `rows` words, each
    run's start reached by that map, and all runs then stepped side by side."""
    rows = -(-count // columns)
    images = np.array([1 << i for i in range(32)], dtype=np.uint32)
    for _ in range(rows):
        images = xorshift32_step(images)
    starts = np.empty(columns, dtype=np.uint32)
    starts[0] = seed
    filled = 1
    jump = images  # the map `rows` steps ahead, then doubled: columns 2^k..2^(k+1)-1 from 0..2^k-1
    while filled < columns:
        n = min(filled, columns - filled)
        starts[filled:filled + n] = _apply_linear(jump, starts[:n])
        jump = _apply_linear(jump, jump)
        filled += n
    table = np.empty((rows, columns), dtype=np.uint32)
    x = starts
    for r in range(rows):
        x = xorshift32_step(x)
        table[r] = x
    return table.T.reshape(-1)[:count]


def below(random16, n):
    """A value in [0, n) from 16 random bits: (r n) >> 16 (the program's below())."""
    return (random16.astype(np.int64) * n) >> 16


def pack(sign_word, exponent, significand):
    """The float of sign_word's bit 31, the biased exponent (1-254) and the significand's 23 bits."""
    return ((sign_word & np.uint32(0x80000000)) | (exponent.astype(np.uint32) << np.uint32(23))
            | (significand & np.uint32(0x7FFFFF))).astype(np.uint32)


def special_significand(word):
    """The program's specialSignificand(): a pattern chosen by bits 23-25, k from bits 26-30."""
    selector = (word >> np.uint32(23)) & np.uint32(7)
    k = ((((word >> np.uint32(26)) & np.uint32(31)) * np.uint32(23)) >> np.uint32(5))
    bit = np.uint32(1) << k
    all_ones = np.uint32(0x7FFFFF)
    patterns = [np.full_like(word, all_ones), np.zeros_like(word), np.full_like(word, 0x400000), bit, all_ones ^ bit,
                bit - np.uint32(1), all_ones ^ (bit - np.uint32(1)), word & all_ones]
    return np.choose(selector, patterns).astype(np.uint32)


def exponent_difference(x, y):
    """0-30, small ones the most frequent: the product of two 5-bit values over 32."""
    return ((x.astype(np.int64) & 31) * (y.astype(np.int64) & 31)) >> 5


def apart(exponent, difference):
    return np.where(exponent > difference, exponent - difference, exponent + difference)


def field(word, shift, bits):
    return ((word >> np.uint32(shift)) & np.uint32((1 << bits) - 1)).astype(np.int64)


def draw_pairs(seed, pairs, op):
    """The program's drawPair() for `pairs` pairs: (a, b, class) as arrays, four words a pair. The
    classes: (a) any 32 bits; (b) exponents at the edges of the common paths; (c) significands of
    special patterns; (d) one operand from the table of special values."""
    words = xorshift32_words(seed, 4 * pairs).reshape(pairs, 4)
    w0, w1, w2, w3 = (words[:, i] for i in range(4))
    pair_class = field(w0, 0, 2)
    special = field(w0, 3, 1).astype(bool)
    a, b = w1.copy(), w2.copy()  # (a)

    # (b)
    ma = np.where(special, special_significand(w1), w1)
    mb = np.where(special, special_significand(w2), w2)
    if op == "mul":
        # Ea + Eb within 6 of 128 (bit 2 clear) or 380 (set): at the edges of underflow and overflow.
        total = np.where(field(w0, 2, 1) == 1, 380, 128) + below(field(w0, 16, 16), 13) - 6
        lowest, highest = np.maximum(total - 254, 1), np.minimum(total - 1, 254)
        ea = lowest + below(field(w3, 0, 16), highest - lowest + 1)
        edge_a, edge_b = pack(w1, ea, ma), pack(w2, total - ea, mb)
    else:
        # Exponent differences 0-30, half of the exponents at the ends of the range; a swap; a
        # quarter nearly cancelling (b = -a for a sum, a for a difference, plus -3..3 ulps).
        edge = field(w0, 16, 3)
        ea = np.where(field(w0, 2, 1) == 1, np.where(field(w0, 6, 1) == 1, 254 - edge, 1 + edge),
                      1 + below(field(w3, 0, 16), 254))
        eb = apart(ea, exponent_difference(field(w0, 8, 5), field(w0, 19, 5)))
        first, second = pack(w1, ea, ma), pack(w2, eb, mb)
        swap = field(w0, 7, 1) == 1
        edge_a, edge_b = np.where(swap, second, first), np.where(swap, first, second)
        ulps = ((field(w0, 24, 8) * 7) >> 8) - 3
        near = (edge_a ^ np.uint32(0x80000000)) if op == "add" else edge_a
        cancelling = (near.astype(np.int64) + ulps) & MASK32
        edge_b = np.where(field(w0, 4, 2) == 0, cancelling.astype(np.uint32), edge_b)
    is_b = pair_class == 1
    a, b = np.where(is_b, edge_a, a), np.where(is_b, edge_b, b)

    # (c)
    if op == "mul":
        special_a = pack(w1, 64 + field(w3, 0, 7), special_significand(w1))
        special_b = pack(w2, 64 + field(w3, 8, 7), special_significand(w2))
    else:
        ea = 1 + below(field(w3, 0, 16), 254)
        special_a = pack(w1, ea, special_significand(w1))
        special_b = pack(w2, apart(ea, exponent_difference(field(w3, 16, 8), field(w3, 24, 8))), special_significand(w2))
    is_c = pair_class == 2
    a, b = np.where(is_c, special_a, a), np.where(is_c, special_b, b)

    # (d)
    tabled = SPECIAL_OPERANDS[field(w0, 2, 4)]
    other = np.where(field(w0, 6, 1) == 1, w1, pack(w1, 64 + field(w2, 0, 7), w1))
    tabled_first = field(w0, 7, 1) == 1
    is_d = pair_class == 3
    a = np.where(is_d, np.where(tabled_first, tabled, other), a)
    b = np.where(is_d, np.where(tabled_first, other, tabled), b)
    return a.astype(np.uint32), b.astype(np.uint32), pair_class


def fnv1a(words, hash_value=FNV_OFFSET):
    """FNV-1a over 32-bit words: hash = (hash ^ word) * 16777619 modulo 2^32 (the program's fnv1a)."""
    for word in words.tolist():
        hash_value = ((hash_value ^ word) * FNV_PRIME) & MASK32
    return hash_value


def canonical(bits):
    """NaNs as 0x7fc00000 (the program's hash does not compare NaN payloads)."""
    return np.where((bits & np.uint32(0x7FFFFFFF)) > np.uint32(0x7F800000), np.uint32(CANONICAL_NAN), bits)


def host_expectation(op, seed, pairs):
    """The hashes the program must print if its routine is IEEE's: per class of the results in the
    normal range, at infinity or NaN; of all of those; of the results below the normal range (zeros
    and subnormals), which the program keeps apart; of the operands."""
    a, b, pair_class = draw_pairs(seed, pairs, op)
    with np.errstate(all="ignore"):
        results = HOST_OPERATIONS[op](a.view(np.float32), b.view(np.float32)).view(np.uint32)
    results = canonical(results)
    tiny = (results & np.uint32(0x7F800000)) == 0
    class_hashes = [fnv1a(results[(pair_class == c) & ~tiny]) for c in range(4)]
    operands = np.stack([a, b], axis=1).reshape(-1)
    return {"class_hashes": class_hashes, "hash": fnv1a(np.array(class_hashes, dtype=np.uint32)),
            "tiny_results": int(np.sum(tiny)), "tiny_hash": fnv1a(results[tiny]), "operand_hash": fnv1a(operands),
            "class_pairs": [int(np.sum(pair_class == c)) for c in range(4)]}


def wrapped_routines(mcu, variable="SOFT_FLOAT_ALL"):
    """The routines a link wraps, by the program's names: --wrap=__mulsf3 is "mul" (the check's
    link: every routine of soft_float_*.S; SOFT_FLOAT_LINK: those the chip's board links)."""
    wraps = re.findall(r"--wrap=(\S+)", makefile_value(variable, mcu))
    names = []
    for symbol in wraps:
        match = re.fullmatch(r"__(\w+)sf3", symbol)
        assert match, f"SOFT_FLOAT_LINK wraps {symbol}, which the check does not know how to name"
        names.append(match.group(1))
    return names


def test_the_host_generator_is_the_programs_xorshift32():
    """The vectorised generator gives the word-by-word sequence, across its columns' seams."""
    for count in (1, 5, 4096, 10007):
        assert np.array_equal(xorshift32_words(0x9E3779B9, count, columns=64), xorshift32_scalar(0x9E3779B9, count))


def test_the_host_oracle_rounds_to_nearest_even_with_subnormals():
    """numpy's float32 arithmetic is the IEEE oracle this test relies on: a product exactly half-way
    rounds to even, and products below the normal range are subnormal, not flushed to zero."""
    one_plus_ulp, one_and_half = np.uint32(0x3F800001).view(np.float32), np.float32(1.5)
    assert (one_plus_ulp * one_and_half).view(np.uint32) == 0x3FC00002  # 1.5 + 1.5 ulp: the tie to even
    assert (np.float32(1.5) * np.uint32(0x00000001).view(np.float32)).view(np.uint32) == 0x00000002
    assert (np.uint32(0x00800000).view(np.float32) * np.float32(0.5)).view(np.uint32) == 0x00400000


@pytest.mark.parametrize("mcu", MCUS)
def test_soft_float_routines_agree_with_avr_libc_and_ieee(mcu):
    build("soft-float-check", mcu)
    build("sim", mcu)
    elf = BUILD / mcu / "soft-float-check.elf"
    pairs = int(makefile_value("SOFT_FLOAT_CHECK_PAIRS", mcu))
    routines = wrapped_routines(mcu)
    assert routines, "SOFT_FLOAT_ALL wraps no routine: nothing to check"
    board_links = wrapped_routines(mcu, "SOFT_FLOAT_LINK")
    assert set(board_links) <= set(routines), f"the board links {board_links}, the check covers {routines}"
    stdout, _ = run_stdout(elf, seconds=len(routines) * pairs * SIMULATED_SECONDS_PER_PAIR + 1, mcu=mcu,
                           timeout=int(len(routines) * pairs * WALL_SECONDS_PER_PAIR) + 60)
    lines = [json.loads(line) for line in stdout.decode().splitlines() if line.startswith("{")]
    assert lines and lines[-1] == {"done": True}, stdout.decode()
    checked = {line["op"]: line for line in lines[:-1]}
    assert sorted(checked) == sorted(routines), f"the link wraps {routines}, the program checked {sorted(checked)}"
    failures = []
    for op, line in checked.items():
        print(f"\n{mcu} {op}: {line['pairs']} pairs, {line['mismatches']} mismatches with avr-libc, "
              f"{line['cycles_ours']} cycles against avr-libc's {line['cycles_theirs']} (mean over "
              f"{line['timed_pairs']} normal pairs, call and return not counted)")
        assert line["pairs"] == pairs
        expected = host_expectation(op, line["seed"], pairs)
        assert line["operand_hash"] == expected["operand_hash"], f"{op}: the host's generator drew other pairs"
        if line["mismatches"]:
            failures.append(f"{op}: {line['mismatches']} of {pairs} results differ from avr-libc's; the first "
                            f"(a, b, ours, theirs): {line['first']}")
        differing = [f"({'abcd'[c]}) ({expected['class_pairs'][c]} pairs)" for c in range(4)
                     if line["class_hashes"][c] != expected["class_hashes"][c]]
        if differing:
            failures.append(f"{op}: our results differ from the host's IEEE float32 results in class(es) "
                            f"{', '.join(differing)} (results in the normal range, infinities and NaNs)")
        else:
            assert line["hash"] == expected["hash"]
        if line["tiny_results"] != expected["tiny_results"]:
            failures.append(f"{op}: {line['tiny_results']} results below the normal range, IEEE's {expected['tiny_results']}")
        elif line["tiny_hash"] != expected["tiny_hash"]:
            why = (f"{op}: of the {line['tiny_results']} results below the normal range (zeros, subnormals), "
                   f"some differ from the host's IEEE results")
            if op in AVR_LIBC_TINY_RESULTS_NOT_IEEE:
                warnings.warn(why + " (avr-libc's rounding of subnormal products, AVR_LIBC_TINY_RESULTS_NOT_IEEE; "
                              "ours are avr-libc's)")
            else:
                failures.append(why)
        else:
            print(f"{mcu} {op}: the {line['tiny_results']} results below the normal range are IEEE's too")
    assert not failures, "\n".join(failures)
