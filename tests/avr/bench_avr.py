"""AVR benchmark: one JSON line per chip, estimator and mode on stdout (issue 14), every figure
measured on that chip's own ELF in simavr:

    {"mcu": "atmega328p"|"atmega2560", "estimator": ..., "mode": "6d"|"9d", "cycles_per_update": N,
     "flash_bytes": F, "ram_bytes": R, "stack_peak_bytes": S, "max_update_rate_hz": H, "what": ...,
     "value": N, "unit": ..., "peer": ...}

- cycles_per_update: the mean of one estimator update over 40 updates of a tumble, 6D (as with an
  MPU-6050) or 9D (as with an MPU-9250: the earth's field with each sample), in the estimator
  benchmark program built for that chip (firmware/main/arduino_avr_bench.cpp: the firmware's Timer1
  counts the CPU cycles; simavr's own cycle count between the edges of the marker pin the program
  raises around each update is cycles_per_update_simulator; cycles_max the longest update). Then
  the program keeps still for 5 s: cycles_at_rest (the mean) and cycles_at_rest_max time the
  updates once rest is detected (the MEKF then also measures the gyroscope's bias). When that
  program does not fit the chip, the board firmware's own timing of the update it runs
  (STRAPDOWN_ESTIMATOR_STATUS execution time). meets_budget: every update timed, moving and at
  rest, within the budget.
- cycles_per_update_in_app (the chip's default estimator): the board firmware's own timing of its
  update (the median), with the simulated MPU-6050 (6D) or MPU-9250 (9D); it includes the
  interrupts served meanwhile (the UART's transmit ring, the timers).
- flash_bytes, ram_bytes: the chip's board firmware (avr-size: flash = .text + .data, static RAM =
  .data + .bss), the build that carries the estimator (the chip's default, else ESTIMATORS=all).
- stack_peak_bytes: the deepest the stack went (SP traced instruction by instruction) in that board
  firmware while the host listed the parameters, had a set refused and saved (`strapdown params`).
- max_update_rate_hz: 16 MHz / cycles_per_update, the estimator alone.
- app_max_rate_hz (the chip's default estimator): the rate the whole application keeps, the
  attitudes it publishes per second with the sensor at 200 Hz (above what the application keeps,
  so that the figure is the application's, not the sensor's; the Mega's default is 100 Hz), with
  the MPU-6050 (6D) or the MPU-9250 (9D).

A build over its chip's budgets is not run: its line says why (`board_firmware`), with the sizes of
the measured link and null for what could not be measured.

usage: python tests/avr/bench_avr.py        (from the repository root; `make bench-avr`)
"""

import json
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "support"))

from avr_sim import (BUILD, F_CPU, REPO, PtyBoard, build, decode, dialect_stream_request, makefile_value,  # noqa: E402
                     missing_tools, run_stdout, sizes, strapdown)

CHIPS = ("atmega2560", "atmega328p")
ESTIMATORS = ("aqua-kf", "mekf")
MODES = ("6d", "9d")
CARRIES = {"aqua_kf": ("aqua-kf",), "mekf": ("mekf",), "all": ("aqua-kf", "mekf")}
DEFAULT = {"aqua_kf": "aqua-kf", "mekf": "mekf", "all": "aqua-kf"}  # the AVR boards' default estimator (arduino_avr_board.cpp)
BUDGET_CYCLES = 100_000  # per update, so that 100 Hz leaves room for the I²C read and MAVLink (issue 14)


def make(target, mcu, **variables):
    """Builds; returns None, or the one-line reason the build is over its chip's budgets."""
    out = variables.get("OUT", f"build/avr/{mcu}")
    args = ["make", "-s", "-f", "firmware/platform/avr/Makefile", f"MCU={mcu}", f"PYTHON={sys.executable}", "-j2", target]
    result = subprocess.run(args + [f"{k}={v}" for k, v in variables.items()], cwd=REPO, capture_output=True, text=True)
    reason = REPO / out / "over-budget.txt"
    if result.returncode != 0 and target == "board" and reason.exists():
        return reason.read_text().strip()
    if result.returncode != 0:
        # the linker's overflow lines, without its path: "region `text' overflowed by N bytes"
        lines = [l.split(": ", 1)[-1] for l in (result.stdout + result.stderr).splitlines() if "overflowed" in l]
        return "; ".join(lines) or "the build failed: " + (result.stdout + result.stderr).strip()[-300:]
    return None


def bench_program(estimator, mode):
    return f"strapdown-bench-{estimator}{'-9d' if mode == '9d' else ''}.elf"


def estimator_bench(mcu, estimator, mode):
    elf = BUILD / mcu / bench_program(estimator, mode)
    out, info = run_stdout(elf, 30.0, mcu, extra=("--marker-skip", "5"))
    return json.loads(out.decode().strip().splitlines()[-1]), info


def in_app_cycles(elf, mcu, mode):
    data, info = run_stdout(elf, 8.0, mcu, send=dialect_stream_request(), extra=("--mpu9250",) if mode == "9d" else ())
    status = [m for m in decode(data) if m.get_type() == "STRAPDOWN_ESTIMATOR_STATUS"][5:]
    times = sorted(s.execution_time for s in status)
    return (round(times[len(times) // 2] * F_CPU * 1e-6) if times else None), info


def out_of_range(link, name):
    """A value out of range, as a ground station sends it (the host's CLI would refuse it itself):
    the device refuses it with a STATUSTEXT that formats the value and the range."""
    from pymavlink import mavutil

    conn = mavutil.mavlink_connection(str(link), baud=1000000, source_system=255)
    try:
        conn.mav.param_set_send(1, 1, name.encode(), 1000.0, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
        conn.recv_match(type="PARAM_VALUE", blocking=True, timeout=10)
    finally:
        conn.close()


def deepest_stack(elf, mcu, carried):
    """The stack peak over the parameter protocol's deepest paths: the whole list, refused sets
    (their STATUSTEXTs: the estimator the build leaves out, a value out of range), a save."""
    refused = {"aqua_kf": ("SD_ESTIMATOR", "0"), "mekf": ("SD_ESTIMATOR", "1"), "all": None}[carried]
    tuning = "MEKF_ACC_NOISE" if carried == "mekf" else "AKF_ACC_NOISE"
    with tempfile.TemporaryDirectory() as tmp:
        link = Path(tmp) / "board"
        board = PtyBoard(elf, link, seconds=60, eeprom=Path(tmp) / "eeprom.bin", mcu=mcu)
        try:
            strapdown("params", "list", "--serial", str(link), "--timeout", "10")
            if refused:
                strapdown("params", "set", *refused, "--serial", str(link), "--timeout", "10")
            out_of_range(link, tuning)
            strapdown("params", "save", "--serial", str(link), "--timeout", "10")
        finally:
            info = board.stop()
    return info


def app_max_rate(mcu, mode):
    """The rate the whole application keeps: the board firmware with the sensor at 200 Hz, above
    what the application keeps, counting the attitudes it publishes per second (9D: with the
    simulated MPU-9250, whose AK8963 measures at 100 Hz)."""
    out = f"build/avr/{mcu}-rate200"
    if make("board", mcu, RATE_HZ=200, OUT=out):
        return None
    data, _ = run_stdout(REPO / out / "strapdown-board.elf", 11.0, mcu, extra=("--mpu9250",) if mode == "9d" else ())
    stamps = [m.time_boot_ms for m in decode(data) if m.get_type() == "ATTITUDE_QUATERNION" and m.time_boot_ms > 1000]
    return round((len(stamps) - 1) / ((stamps[-1] - stamps[0]) * 1e-3), 1) if len(stamps) > 1 else None


def board_build(mcu, estimator):
    """The chip's board firmware that carries `estimator`: (elf, over-budget reason or None,
    ESTIMATORS of that build)."""
    chosen = makefile_value("ESTIMATORS", mcu)
    if estimator in CARRIES[chosen]:
        return BUILD / mcu / "strapdown-board.elf", make("board", mcu), chosen
    out = f"build/avr/{mcu}-all"
    return REPO / out / "strapdown-board.elf", make("board", mcu, ESTIMATORS="all", OUT=out), "all"


def bench_line(mcu, estimator, mode, elf, reason, carried, measured):
    """The line of one estimator in one mode on one chip; `measured` keeps what its board ELF gave."""
    record = {"mcu": mcu, "estimator": estimator, "mode": mode}
    if reason:
        unchecked = elf.with_name("strapdown-board.unchecked.elf")
        flash, ram = sizes(unchecked) if unchecked.exists() else (None, None)
        record.update(flash_bytes=flash, ram_bytes=ram, stack_peak_bytes=None,
                      board_firmware=f"does not fit ({carried}): {reason}")
    else:
        flash, ram = sizes(elf)
        if elf not in measured:
            measured[elf] = deepest_stack(elf, mcu, carried)
        stack = measured[elf]
        record.update(flash_bytes=flash, ram_bytes=ram, stack_peak_bytes=stack["stack_bytes"],
                      stack_never_used_bytes=stack["stack_free_bytes"], board_firmware=f"fits ({carried})",
                      ram_with_stack_and_margin_bytes=ram + stack["stack_bytes"] + 64,
                      ram_size_bytes=int(makefile_value("RAM_SIZE", mcu)))
        if estimator == DEFAULT[carried]:
            record["cycles_per_update_in_app"] = in_app_cycles(elf, mcu, mode)[0]
    cycles = longest = None
    program = bench_program(estimator, mode)
    bench_reason = make(f"build/avr/{mcu}/{program}", mcu)
    if not bench_reason:
        line, info = estimator_bench(mcu, estimator, mode)
        assert info["stack_free_bytes"] >= 0, f"the {mcu} benchmark program's stack ran into its static data"
        assert line["mode"] == mode, line
        cycles, longest = line["cycles_per_update"], max(line["cycles_max"], line["cycles_at_rest_max"])
        record.update(cycles_per_update_simulator=round(info["marker_mean_cycles"]), cycles_min=line["cycles_min"],
                      cycles_max=line["cycles_max"], cycles_at_rest=line["cycles_at_rest"],
                      cycles_at_rest_max=line["cycles_at_rest_max"], rest_updates=line["rest_updates"],
                      filter_object_bytes=line["filter_bytes"],
                      cycles_measured_by=f"the estimator benchmark program on this chip (Timer1): {program}")
    elif record.get("cycles_per_update_in_app"):
        cycles = longest = record["cycles_per_update_in_app"]
        record["cycles_measured_by"] = (f"the board firmware on this chip (STRAPDOWN_ESTIMATOR_STATUS); the "
                                        f"benchmark program does not fit: {bench_reason}")
    else:
        record["cycles_measured_by"] = f"not measured: the benchmark program does not fit: {bench_reason}"
    if estimator == DEFAULT[carried] and not reason and carried == makefile_value("ESTIMATORS", mcu):
        record["app_max_rate_hz"] = app_max_rate(mcu, mode)
    record.update(cycles_per_update=cycles, max_update_rate_hz=round(F_CPU / cycles, 1) if cycles else None,
                  meets_budget=cycles is not None and max(cycles, longest) <= BUDGET_CYCLES)
    record.update(what=f"{estimator} {mode.upper()} update on the {mcu} (16 MHz)", value=cycles,
                  unit=f"CPU cycles per {mode.upper()} update (mean), simavr", peer=f"budget {BUDGET_CYCLES} cycles (issue 14)")
    first = ("mcu", "estimator", "mode", "cycles_per_update", "flash_bytes", "ram_bytes", "stack_peak_bytes",
             "max_update_rate_hz", "what", "value", "unit", "peer")  # the line, then the rest
    return {**{k: record[k] for k in first}, **record}


def main():
    missing = missing_tools()
    if missing:
        print(f"bench-avr: AVR tools missing: {', '.join(missing)} (make test-avr installs them)", file=sys.stderr)
        return 1
    build("sim")
    for mcu in CHIPS:
        measured = {}  # per board ELF: its stack peak, measured once
        for estimator in ESTIMATORS:
            elf, reason, carried = board_build(mcu, estimator)
            for mode in MODES:
                print(json.dumps(bench_line(mcu, estimator, mode, elf, reason, carried, measured)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
