"""Helpers of the AVR tests: build the AVR firmware and the simavr harness (once per session),
run the harness bounded, decode MAVLink. Skips with the reason when avr-gcc or simavr is missing
(`make test-avr` installs them)."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
MCU = "atmega2560"
BUILD = REPO / "build" / "avr"
SIM = BUILD / "avr-board-sim"
F_CPU = 16_000_000


def missing_tools():
    missing = [tool for tool in ("avr-g++", "avr-size", "avr-nm", "make", "cc", "pkg-config") if shutil.which(tool) is None]
    if not Path("/usr/include/simavr/sim_avr.h").exists():
        missing.append("libsimavr-dev")
    return missing


def build(target="board", mcu=MCU, **variables):
    """Builds with firmware/platform/avr/Makefile (incremental); returns nothing, fails on error."""
    missing = missing_tools()
    if missing:
        pytest.skip("AVR tools missing: " + ", ".join(missing) + " (make test-avr installs them with apt)")
    args = ["make", "-s", "-f", "firmware/platform/avr/Makefile", f"MCU={mcu}", f"PYTHON={sys.executable}", "-j2", target]
    args += [f"{k}={v}" for k, v in variables.items()]
    result = subprocess.run(args, cwd=REPO, capture_output=True, text=True, timeout=900)
    assert result.returncode == 0, result.stdout + result.stderr


def makefile_value(variable, mcu=MCU, **variables):
    """A variable of firmware/platform/avr/Makefile for that chip (its per-MCU block): the one
    statement of each build fact, which the tests read instead of repeating it."""
    result = subprocess.run(["make", "-s", "--no-print-directory", "-f", "firmware/platform/avr/Makefile",
                             f"print-{variable}", f"MCU={mcu}", f"PYTHON={sys.executable}",
                             *(f"{k}={v}" for k, v in variables.items())],
                            cwd=REPO, capture_output=True, text=True, check=True)
    return result.stdout.strip()


# The chips the board tests run on, each with its board firmware's own budgets and settings
# (Makefile); a chip the application does not fit yet is skipped with the build's one-line reason.
BOARD_MCUS = ("atmega2560", "atmega328p")
_over_budget = {}
# A board firmware over its flash budget alone (static RAM with the stack reserve fits) still runs
# its functional tests, on the program the link measured (strapdown-board.unchecked.elf) in the
# simulated chip with its flash enlarged (avr-board-sim --flash-bytes: the chip's own core,
# registers, RAM, EEPROM and vectors, only more flash), so that its code is tested before it fits;
# the test of the budgets skips with the reason, and a warning in the summary says which chip ran so.
ENLARGED_FLASH_BYTES = 65536
_enlarged_flash = {}  # ELF path -> why it is over its flash budget


def board_elf(mcu=MCU):
    """The board firmware of `mcu`, built (incrementally) with the harness; skips, saying why,
    when it is over that chip's budgets (`make ... board-if-fits` prints the same line)."""
    if mcu in _over_budget:
        pytest.skip(_over_budget[mcu])
    build("board-if-fits", mcu)
    build("sim", mcu)
    reason = BUILD / mcu / "over-budget.txt"
    unchecked = BUILD / mcu / "strapdown-board.unchecked.elf"
    if reason.exists() and reason.read_text().startswith("flash ") and "static RAM" not in reason.read_text() \
            and unchecked.exists():
        why = reason.read_text().strip()
        _enlarged_flash[str(unchecked)] = why
        warnings.warn(f"{mcu}: the board firmware is over its flash budget ({why}): its tests run in simavr with "
                      f"the chip's flash enlarged to {ENLARGED_FLASH_BYTES} B; the budget test skips")
        return unchecked
    if reason.exists():
        _over_budget[mcu] = (f"{mcu}: the board firmware does not fit yet: {reason.read_text().strip()} "
                             f"(make -f firmware/platform/avr/Makefile MCU={mcu} says so; nothing to run)")
        pytest.skip(_over_budget[mcu])
    return BUILD / mcu / "strapdown-board.elf"


def symbol(elf, name):
    out = subprocess.run(["avr-nm", str(elf)], capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        fields = line.split()
        if len(fields) == 3 and fields[2] == name:
            return int(fields[0], 16) & 0xFFFF  # data addresses carry simavr's 0x800000 offset
    raise AssertionError(f"{name} not in {elf}")


def symbol_names(elf):
    """Every symbol the ELF defines (avr-nm)."""
    out = subprocess.run(["avr-nm", str(elf)], capture_output=True, text=True, check=True).stdout
    return {line.split()[2] for line in out.splitlines() if len(line.split()) == 3}


def sizes(elf):
    """(flash, static RAM) in bytes, from avr-size: flash = .text + .data, RAM = .data + .bss."""
    out = subprocess.run(["avr-size", str(elf)], capture_output=True, text=True, check=True).stdout.splitlines()[1]
    text, data, bss = (int(v) for v in out.split()[:3])
    return text + data, data + bss


def over_flash_budget(elf):
    """Why `elf` (from board_elf) is over its flash budget, or None when it fits."""
    return _enlarged_flash.get(str(elf))


def sim_args(elf, mcu=MCU, seconds=10.0, extra=()):
    enlarged = ["--flash-bytes", str(ENLARGED_FLASH_BYTES)] if over_flash_budget(elf) else []
    return [str(SIM), "--firmware", str(elf), "--mcu", mcu, "--seconds", str(seconds),
            "--stack-from", hex(symbol(elf, "_end")), *enlarged, *extra]


def dialect_stream_request(system=1):
    """What a Strapdown host sends when it first hears a board: the request for the dialect's
    STRAPDOWN_ESTIMATOR_STATUS (host/strapdown/protocol/dialect_streams.py), which a board sends
    only when asked."""
    from strapdown.protocol import dialect
    from strapdown.protocol.dialect_streams import DIALECT_STREAMS

    d = dialect()
    mav = d.MAVLink(None, srcSystem=255, srcComponent=190)
    return b"".join(mav.command_long_encode(system, 1, d.MAV_CMD_SET_MESSAGE_INTERVAL, 0, getattr(d, f"MAVLINK_MSG_ID_{n}"),
                                            us, 0, 0, 0, 0, 0).pack(mav) for n, us in DIALECT_STREAMS.items())


def run_stdout(elf, seconds, mcu=MCU, extra=(), timeout=120, send=b""):
    """Runs the board as fast as it simulates, its UART on stdout (and `send` into it from the
    start, as a host would); returns (bytes, summary dict)."""
    result = subprocess.run(["timeout", str(timeout), *sim_args(elf, mcu, seconds, ("--fast", "--stdout", *extra))],
                            capture_output=True, timeout=timeout + 10, input=send)
    assert result.returncode == 0, result.stderr.decode(errors="replace")
    return result.stdout, summary(result.stderr.decode())


def summary(stderr_text):
    lines = [l for l in stderr_text.splitlines() if l.startswith("{")]
    assert lines, stderr_text
    return json.loads(lines[-1])


class PtyBoard:
    """The simulated board behind a pseudo-terminal, in real time, for the host's commands."""

    def __init__(self, elf, link, seconds=120.0, eeprom=None, mcu=MCU, extra=()):
        extra = ["--pty", str(link)] + (["--eeprom", str(eeprom)] if eeprom else []) + list(extra)
        self.link = Path(link)
        self.process = subprocess.Popen(["timeout", str(int(seconds) + 30), *sim_args(elf, mcu, seconds, extra)],
                                        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        end = time.monotonic() + 10
        while not self.link.exists():
            assert self.process.poll() is None, self.process.stderr.read()
            assert time.monotonic() < end, "the simulator made no pty"
            time.sleep(0.05)

    def stop(self):
        """Stops it as a power-off (SIGTERM: the harness saves the EEPROM); returns its summary."""
        if self.process.poll() is None:
            # `timeout` forwards SIGTERM to the harness
            self.process.send_signal(signal.SIGTERM)
        _, err = self.process.communicate(timeout=30)
        return summary(err)


def decode(data: bytes):
    """Every MAVLink message of a byte stream, in order (the project dialect)."""
    from strapdown.protocol.session import Session

    return list(Session().feed(data))


def strapdown(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "strapdown", *args], capture_output=True, text=True, timeout=timeout,
                          cwd=os.environ.get("TMPDIR", "/tmp"))
