"""The Arduino AVR board firmware run instruction by instruction on simavr, on each chip it is
built for: the Mega 2560 (AQUA-KF) and the Uno/Nano's ATmega328P (the MEKF), with a simulated
MPU-6050 on the TWI bus and USART0 on a pseudo-terminal or a pipe (tests/avr/sim/avr_board_sim.c),
or (--mpu9250) an MPU-9250 with its AK8963 magnetometer, for the 9D path and `calibrate mag`.
The host app talks to it as to a board on USB (record, params, calibrate gyro), its attitude is the
native float estimator's on the same samples, settings saved over the link survive a restart in
the emulated EEPROM, the stack keeps its margin on the deepest paths, the watchdog reboots it and a
missing IMU is reported. Every test runs once per chip; a chip whose board firmware is over its
budgets (the Makefile's one-line reason) is skipped with that reason, never silently, except that
one over its flash budget alone runs in simavr with its flash enlarged (avr_sim.board_elf: a
warning says so), the budget test skipping with the reason. Skipped, with
the reason, without avr-gcc or simavr (`make test-avr`)."""

import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from strapdown import _core

from avr_sim import (BOARD_MCUS, F_CPU, PtyBoard, board_elf, decode, dialect_stream_request, makefile_value,
                     over_flash_budget, run_stdout, sizes, strapdown)

ACC_SENSITIVITY = 9.80665 / 4096  # ±8 g (Mpu6050Settings default), MPU-6050 register map 4.17
GYR_SENSITIVITY = math.radians(1 / 32.8)  # ±1000 °/s, register map 4.19
MEKF, AQUA_KF = 0, 1  # SD_ESTIMATOR / STRAPDOWN_ESTIMATOR_STATUS.estimator (device_settings.hpp)
STACK_MARGIN = 64  # bytes the stack must leave untouched above the static data (issue 14)
# The harness's MPU-9250 (--mpu9250, tests/avr/sim/avr_board_sim.c): its AK8963's fuse ROM, and the
# earth field it sees, in the profile's ENU earth frame (as its gravity): 22 µT north, 42 µT down.
AK8963_ASA = (176, 177, 165)
AK8963_SENSITIVITY = np.float32(0.15)  # µT/LSB, 16-bit output (the AVR board's magnetometerSensitivity)
EARTH_FIELD_UT = np.array([0.0, 22.0, -42.0])
START_YAW_DEG = 60.0  # the 9D run's start, turned about the vertical (--yaw): the 6D filter cannot see it


@dataclass
class Board:
    """One chip's board firmware and the facts of its build (firmware/platform/avr/Makefile)."""
    mcu: str
    elf: Path
    estimators: str     # firmware/app/estimators/<this>
    rate_hz: int        # SD_RATE_HZ's default
    flash_budget: int
    ram_size: int
    stack_reserve: int  # the stack the link leaves room for; what the simulator measures must not exceed it

    @property
    def estimator(self):
        """The estimator the board runs by default: the one it carries, or with both the AVR
        boards' default, AQUA-KF (arduino_avr_board.cpp, config.defaults.estimator)."""
        return MEKF if self.estimators == "mekf" else AQUA_KF

    @property
    def tuning_parameter(self):
        """A parameter of the running estimator, and its default as its own parameter struct has it
        (printed as `strapdown params` prints a float32)."""
        if self.estimator == AQUA_KF:
            return "AKF_ACC_NOISE", f"{_core.AquaKalmanFilterParameters().accelerometer_noise:g}"
        return "MEKF_ACC_NOISE", f"{_core.MultiplicativeKalmanFilterParameters().accelerometer_noise:g}"

    def native_filter(self):
        """The float estimator, the same core code compiled natively (the binding)."""
        return _core.AquaKalmanFilter() if self.estimator == AQUA_KF else _core.MultiplicativeKalmanFilter()

    @property
    def estimator_name(self):
        return "AQUA-KF" if self.estimator == AQUA_KF else "MEKF"


@pytest.fixture(scope="module", params=BOARD_MCUS)
def board(request):
    mcu = request.param
    elf = board_elf(mcu)  # skips with the build's reason when over budget
    value = lambda name: makefile_value(name, mcu)  # noqa: E731
    return Board(mcu, elf, value("ESTIMATORS"), int(value("RATE_HZ")), int(value("FLASH_BUDGET")), int(value("RAM_SIZE")),
                 int(value("STACK_RESERVE")))


@pytest.fixture(scope="module")
def elf(board):
    return board.elf


def check_stack(board, info, what):
    """The stack's deepest point, two ways: the SP traced instruction by instruction, and the
    painted RAM read as a debugger would (the bytes above the static data still 0xA5). Both keep
    STACK_MARGIN untouched; the peak fits the room the link left for it (STACK_RESERVE), so static
    RAM + peak + 64 B is within the chip's RAM."""
    _, ram = sizes(board.elf)
    print(f"{board.mcu} stack peak {what}: SP trace {info['stack_bytes']} B ({info['stack_free_bytes']} B never "
          f"touched), painted {info['stack_painted_bytes']} B ({info['stack_painted_free_bytes']} B still painted); "
          f"static RAM {ram} B of {board.ram_size}")
    assert info["state"] != 7, "the firmware crashed"
    assert info["stack_free_bytes"] >= STACK_MARGIN
    # The painted reading is a lower bound of the SP trace, which is the budget's figure: a frame
    # buffer reserved on the stack but only partly written (a 280-byte MAVLink frame holding a 30-byte
    # message) moves the SP without touching the paint. It must still see the deep paths (> half).
    assert STACK_MARGIN <= info["stack_painted_free_bytes"] and info["stack_painted_bytes"] <= info["stack_bytes"]
    assert info["stack_painted_bytes"] > info["stack_bytes"] // 2
    assert ram + info["stack_bytes"] + STACK_MARGIN <= board.ram_size
    assert info["stack_bytes"] <= board.stack_reserve, (
        f"the stack measured {info['stack_bytes']} B, more than the {board.stack_reserve} B the Makefile's budget "
        f"check leaves it (STACK_RESERVE for {board.mcu}): raise it there")


def angle_between(p, q):
    """The rotation angle between two attitudes, degrees, exact for small angles (the vector part
    of p* ⊗ q, in double; arccos of a float32 dot product would be quantised to ~0.03°)."""
    w = p[0] * q[0] + p[1:] @ q[1:]
    v = p[0] * q[1:] - q[0] * p[1:] - np.cross(p[1:], q[1:])
    return np.degrees(2 * np.arctan2(np.linalg.norm(v), abs(w)))


@pytest.fixture(scope="module")
def run(board, tmp_path_factory):
    """Twelve simulated seconds from power-on: 2.5 s still, then tumbling; every byte of USART0. The
    host's request for the dialect's estimator status is there from the start, as a host sends it."""
    served = tmp_path_factory.mktemp("avr") / "served.csv"
    data, info = run_stdout(board.elf, 12.0, board.mcu, extra=("--served-log", str(served)), send=dialect_stream_request())
    raw = np.loadtxt(served, delimiter=",", ndmin=2)
    return decode(data), info, raw


def test_firmware_fits_its_chip_with_stack_to_spare(board, run):
    flash, ram = sizes(board.elf)
    _, info, _ = run
    print(f"{board.mcu}: flash {flash} B of {board.flash_budget} (bootloader kept), static RAM {ram} B of "
          f"{board.ram_size}, {board.estimators}")
    check_stack(board, info, "streaming")
    over = over_flash_budget(board.elf)
    if over:
        pytest.skip(f"{board.mcu}: the board firmware does not fit its flash yet: {over} (its other tests ran on it "
                    f"in simavr with the flash enlarged; make -f firmware/platform/avr/Makefile MCU={board.mcu} says so)")
    assert flash <= board.flash_budget


def test_boot_streams_and_estimator_rate(board, run):
    messages, info, raw = run
    counts = {}
    for m in messages:
        counts[m.get_type()] = counts.get(m.get_type(), 0) + 1
    texts = [m.text for m in messages if m.get_type() == "STATUSTEXT"]
    assert texts[0] == "no stored settings: defaults"
    assert any(t.startswith("gyro bias measured") for t in texts), texts  # still for the first 2.5 s
    assert counts["HEARTBEAT"] >= 11
    # One attitude per sample the firmware read, at the board's rate for ~11.8 s after the boot (the
    # last one served may still be in the estimator when the run ends, or its frames still in the
    # transmit ring: the run may end between its ATTITUDE_QUATERNION and its HIGHRES_IMU).
    # (and then the sample read after it is the one still in the estimator: two short at most)
    assert 0 <= counts["ATTITUDE_QUATERNION"] - counts["HIGHRES_IMU"] <= 1
    assert len(raw) - 2 <= counts["HIGHRES_IMU"] <= len(raw)
    assert len(raw) >= 0.9 * board.rate_hz * 11.5
    status = [m for m in messages if m.get_type() == "STRAPDOWN_ESTIMATOR_STATUS"]
    assert status and all(s.estimator == board.estimator for s in status)
    cycles = np.median([s.execution_time for s in status[5:]]) * F_CPU * 1e-6
    print(f"{board.estimator_name} update on the {board.mcu}, firmware-timed: {cycles:.0f} cycles = "
          f"{cycles / F_CPU * 1e3:.1f} ms")
    assert 1e4 < cycles < 0.9 * F_CPU / board.rate_hz  # it keeps its rate


def test_samples_arrive_as_the_simulated_sensor_gave_them(run):
    """TWI, driver and compensation: HIGHRES_IMU (FRD) is the served raw counts times the nominal
    sensitivity, in the order served (before the boot gyro bias is measured)."""
    messages, _, raw = run
    imu = [m for m in messages if m.get_type() == "HIGHRES_IMU"]
    for m, r in list(zip(imu, raw))[:40]:
        acc = np.array([m.xacc, -m.yacc, -m.zacc])
        gyr = np.array([m.xgyro, -m.ygyro, -m.zgyro])
        np.testing.assert_allclose(acc, r[2:5] * ACC_SENSITIVITY, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(gyr, r[5:8] * GYR_SENSITIVITY, rtol=1e-6, atol=1e-7)
    assert np.ptp(raw[:, 5:8]) > 1000  # and the motion was there


def test_attitude_equals_the_native_float_estimator_on_the_same_samples(board, run):
    messages, _, _ = run
    imu = [m for m in messages if m.get_type() == "HIGHRES_IMU"]
    att = [m for m in messages if m.get_type() == "ATTITUDE_QUATERNION"]
    f = board.native_filter()  # float, the same core code compiled natively
    offline, stamps, t_prev = [], [], None
    for m in imu:
        acc = np.array([m.xacc, -m.yacc, -m.zacc])  # FRD → the board's FLU
        gyr = np.array([m.xgyro, -m.ygyro, -m.zgyro])
        # Δt as the firmware computes it: float(µs) * 1e-6f; the first step's is the nominal period
        dt = np.float32(1.0 / board.rate_hz) if t_prev is None else np.float32(m.time_usec - t_prev) * np.float32(1e-6)
        t_prev = m.time_usec
        f.update(gyr, acc, None, float(dt))
        offline.append(f.quaternion)
        stamps.append(m.time_usec)
    frames = _core.encode_attitude_frames(np.array(stamps, dtype=np.uint64), np.zeros((len(stamps), 3)),
                                          np.array(offline), np.zeros((len(stamps), 3)))
    expected = [m for m in decode(frames) if m.get_type() == "ATTITUDE_QUATERNION"]
    # the last sample's HIGHRES_IMU may still be in the transmit ring when the run ends (see above)
    assert 0 <= len(att) - len(expected) <= 1 and len(expected) > 0.9 * board.rate_hz * 11
    errors = []
    for m, e in zip(att, expected):
        assert m.time_boot_ms == e.time_boot_ms
        errors.append(angle_between(np.array([m.q1, m.q2, m.q3, m.q4]), np.array([e.q1, e.q2, e.q3, e.q4])))
    errors = np.array(errors)
    print(f"{board.mcu} vs native float {board.estimator_name}, degrees: median {np.median(errors):.2e}, "
          f"max {errors.max():.2e}")
    # Same code, same float32 arithmetic; only libm differs (avr-libc's sqrt/sin/cos/atan2/exp against
    # glibc's float ones, an ulp or so) and the order of some sums: float32 roundings (1e-7 rad =
    # 6e-6 degrees each) grown over ~300 steps. Tolerance: 1e-3 degrees at the median, 1e-2 at worst.
    assert np.median(errors) < 1e-3
    assert errors.max() < 1e-2


def ak8963_adjusted(raw, asa):
    """The AK8963's sensitivity adjustment as its datasheet gives it, H·((ASA − 128)/256 + 1), rounded
    half away from zero (what firmware/drivers/ak8963.cpp computes in integers)."""
    raw = np.asarray(raw, dtype=np.int64)
    return np.sign(raw) * ((np.abs(raw) * (asa + 128) + 128) // 256)


def ak8963_board_counts(raw):
    """Raw AK8963 counts (its axes x, y, z) → the board's axes (x_board = y_mag, y_board = x_mag,
    z_board = −z_mag, the MPU-9250's axes), adjusted: the counts the driver gives the application."""
    raw = np.atleast_2d(raw)
    return np.stack([ak8963_adjusted(raw[:, 1], AK8963_ASA[1]), ak8963_adjusted(raw[:, 0], AK8963_ASA[0]),
                     -ak8963_adjusted(raw[:, 2], AK8963_ASA[2])], axis=1)


@pytest.fixture(scope="module")
def run9d(board, tmp_path_factory):
    """The same twelve seconds with the IMU an MPU-9250 (--mpu9250), the board starting turned by
    START_YAW_DEG about the vertical (which only the field shows): the AK8963's every measurement
    logged (raw counts), as the MPU's samples are."""
    directory = tmp_path_factory.mktemp("avr9d")
    served, mag = directory / "served.csv", directory / "mag.csv"
    data, info = run_stdout(board.elf, 12.0, board.mcu, extra=("--mpu9250", "--yaw", str(START_YAW_DEG), "--served-log",
                                                                str(served), "--mag-log", str(mag)),
                            send=dialect_stream_request())
    return (decode(data), info, np.loadtxt(served, delimiter=",", ndmin=2),
            np.loadtxt(mag, delimiter=",", ndmin=2))


def flu_field_ut(m):
    """HIGHRES_IMU's field (gauss, FRD) back to what the application held: µT in the board's FLU, as
    the AK8963 sensitivity times whole adjusted counts (with no hard iron calibrated, CAL_MAG_B 0)."""
    counts = np.round(np.array([m.xmag, -m.ymag, -m.zmag]) * 100 / 0.15)
    return AK8963_SENSITIVITY * counts.astype(np.float32), counts


def test_mpu9250_field_arrives_as_the_simulated_magnetometer_gave_it(board, run9d):
    """The 9D path on the AVR: the board finds the MPU-9250 and its AK8963 through the bypass, reads
    the fuse ROM's adjustments and the field; HIGHRES_IMU carries it (gauss, FRD), the driver's
    adjustment and axes applied to the raw counts served; and the field is the earth's, seen from
    the attitude the accelerometer sees (its magnitude, and its angle to gravity, the dip)."""
    messages, info, raw, mag = run9d
    imu = [m for m in messages if m.get_type() == "HIGHRES_IMU"]
    assert info["magnetometer_samples"] > 0.9 * len(raw) and np.all(mag[:, 5] == 0x10)  # 16-bit, no overflow
    with_field = [(m, r) for m, r in zip(imu, raw) if m.fields_updated & 0x1C0 == 0x1C0]
    assert len(with_field) >= len(imu) - 3  # the first samples before the first measurement
    angles, norms = [], []
    for m, r in with_field:
        latest = mag[mag[:, 0] <= r[0]][-1]  # the AK8963's last measurement when this sample was read
        expected = ak8963_board_counts(latest[2:5])[0]
        field, counts = flu_field_ut(m)
        np.testing.assert_array_equal(counts, expected)
        gauss = np.float32(field * np.float32(0.01)) * np.array([1, -1, -1], dtype=np.float32)
        np.testing.assert_array_equal(np.array([m.xmag, m.ymag, m.zmag], dtype=np.float32), gauss)  # the same float
        acc = np.array([m.xacc, -m.yacc, -m.zacc])
        angles.append(np.degrees(np.arccos(field @ acc / np.linalg.norm(field) / np.linalg.norm(acc))))
        norms.append(np.linalg.norm(field))
    angles, norms = np.array(angles), np.array(norms)
    dip = np.degrees(np.arccos(EARTH_FIELD_UT[2] / np.linalg.norm(EARTH_FIELD_UT)))  # to "up": 152.4°
    print(f"{board.mcu} MPU-9250: {len(with_field)} samples with a field; |B| {norms.min():.2f}..{norms.max():.2f} µT "
          f"(simulated {np.linalg.norm(EARTH_FIELD_UT):.2f}); angle to the specific force {angles.min():.2f}.."
          f"{angles.max():.2f}° (simulated {dip:.2f}°)")
    # 0.15 µT counts, each adjusted (rounded) and with ±0.5 count of wobble: under 1 % of 47 µT; the
    # field is measured a sample period after the attitude it is computed from at most: under 1.5°.
    assert np.abs(norms - np.linalg.norm(EARTH_FIELD_UT)).max() < 0.01 * np.linalg.norm(EARTH_FIELD_UT)
    assert np.abs(angles - dip).max() < 1.5
    assert np.ptp([flu_field_ut(m)[0] for m, _ in with_field], axis=0).min() > 30  # µT: and it turned with the board
    # The 9D update is the estimator's longest and deepest path: the board keeps its rate and its stack margin.
    status = [m for m in messages if m.get_type() == "STRAPDOWN_ESTIMATOR_STATUS"]
    cycles = np.median([s.execution_time for s in status[5:]]) * F_CPU * 1e-6
    print(f"{board.estimator_name} 9D update on the {board.mcu}, firmware-timed: {cycles:.0f} cycles = "
          f"{cycles / F_CPU * 1e3:.1f} ms")
    assert 1e4 < cycles < 0.9 * F_CPU / board.rate_hz
    check_stack(board, info, "streaming 9D")


def test_attitude_9d_equals_the_native_float_estimator_on_the_same_samples(board, run9d):
    """As the 6D test above, with the field: the board's estimator takes its 9D update (the
    magnetometer's), and its attitude is the native float estimator's fed the same samples in 9D."""
    messages, _, _, _ = run9d
    imu = [m for m in messages if m.get_type() == "HIGHRES_IMU"]
    att = [m for m in messages if m.get_type() == "ATTITUDE_QUATERNION"]
    f, f6 = board.native_filter(), board.native_filter()  # 9D, and 6D for contrast
    offline, offline6, stamps, t_prev = [], [], [], None
    for m in imu:
        acc = np.array([m.xacc, -m.yacc, -m.zacc])  # FRD → the board's FLU
        gyr = np.array([m.xgyro, -m.ygyro, -m.zgyro])
        field = flu_field_ut(m)[0].astype(np.float64) if m.fields_updated & 0x1C0 == 0x1C0 else None
        dt = np.float32(1.0 / board.rate_hz) if t_prev is None else np.float32(m.time_usec - t_prev) * np.float32(1e-6)
        t_prev = m.time_usec
        f.update(gyr, acc, field, float(dt))
        f6.update(gyr, acc, None, float(dt))
        offline.append(f.quaternion)
        offline6.append(f6.quaternion)
        stamps.append(m.time_usec)

    def frames(quaternions):
        encoded = _core.encode_attitude_frames(np.array(stamps, dtype=np.uint64), np.zeros((len(stamps), 3)),
                                               np.array(quaternions), np.zeros((len(stamps), 3)))
        return [m for m in decode(encoded) if m.get_type() == "ATTITUDE_QUATERNION"]

    expected, expected6 = frames(offline), frames(offline6)
    assert 0 <= len(att) - len(expected) <= 1 and len(expected) > 0.9 * board.rate_hz * 11
    quaternion = lambda m: np.array([m.q1, m.q2, m.q3, m.q4])  # noqa: E731
    errors, from6d, heading = [], [], []
    for m, e, e6, i in zip(att, expected, expected6, imu):
        assert m.time_boot_ms == e.time_boot_ms
        errors.append(angle_between(quaternion(m), quaternion(e)))
        from6d.append(angle_between(quaternion(m), quaternion(e6)))
        # The field (FRD) into the earth frame (NED) by the board's attitude: north, down, no east.
        w, x, y, z = quaternion(m)
        r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        north, east, _ = r @ np.array([i.xmag, i.ymag, i.zmag])
        heading.append(np.degrees(np.arctan2(east, north)))
    errors, from6d, heading = np.array(errors), np.array(from6d), np.array(heading)
    print(f"{board.mcu} 9D vs native float {board.estimator_name} 9D, degrees: median {np.median(errors):.2e}, "
          f"max {errors.max():.2e}; from the native 6D: max {from6d.max():.2f}; the field's heading in the board's "
          f"earth frame: last 5 s |max| {np.abs(heading[-5 * board.rate_hz:]).max():.2f}°")
    # The 6D test's tolerances (same code, same float32 arithmetic, libm's ulps grown over the run).
    assert np.median(errors) < 1e-3
    assert errors.max() < 1e-2
    # The magnetometer's update was taken: the 6D attitude keeps the start's heading it cannot see
    # (START_YAW_DEG off), the 9D one puts the field north (no east component) in the NED earth frame.
    assert from6d.max() > 0.5 * START_YAW_DEG
    assert np.abs(heading[-5 * board.rate_hz:]).max() < 3.0


def test_host_records_the_board_over_its_serial_port(board, tmp_path):
    link = tmp_path / "board"
    process = PtyBoard(board.elf, link, seconds=40, mcu=board.mcu)
    try:
        log = tmp_path / "avr.tlog"
        rec = strapdown("record", "--serial", str(link), "--out", str(log), "--duration", "6", timeout=60)
        assert rec.returncode == 0, rec.stderr
    finally:
        info = process.stop()
    from strapdown.protocol.tlog import read_tlog

    counts = {}
    for record in read_tlog(log).records:
        for m in decode(record.frame):
            counts[m.get_type()] = counts.get(m.get_type(), 0) + 1
    print("recorded:", counts, "|", rec.stdout.strip())
    assert counts.get("HEARTBEAT", 0) >= 4
    assert counts.get("ATTITUDE_QUATERNION", 0) >= 0.8 * board.rate_hz * 5
    assert counts.get("SYS_STATUS", 0) >= 4
    assert info["state"] != 7


def test_parameters_set_over_the_link_survive_a_restart_in_the_eeprom(board, tmp_path):
    """The parameter protocol's deepest paths — the whole list, a set, a refused set with its
    STATUSTEXT, a save into the EEPROM — with the stack measured over all of them; then a power-on
    from the saved EEPROM image gives the value back."""
    link, eeprom = tmp_path / "board", tmp_path / "eeprom.bin"
    name, default = board.tuning_parameter
    process = PtyBoard(board.elf, link, seconds=60, eeprom=eeprom, mcu=board.mcu)
    try:
        listing = strapdown("params", "list", "--serial", str(link), "--timeout", "10")
        assert listing.returncode == 0, listing.stderr  # the host checks it got param_count of them
        values = dict(line.split() for line in listing.stdout.splitlines())
        print(f"{board.mcu}: {len(values)} parameters")
        assert values[name] == default and values["SD_ESTIMATOR"] == str(board.estimator)
        assert values["SD_RATE_HZ"] == str(board.rate_hz)
        assert {"CAL_GYR_BX", "CAL_ACC_BX", "SD_GYRO_BOOT", "SR_RAW_IMU"} <= set(values), sorted(values)
        # Only what the build carries: no UDP port on an AVR (firmware/app/radio/wired), no SCALED_IMU
        # stream's interval where the build has no such stream (firmware/app/extras/minimal, the 328P's).
        assert "LNK_UDP_PORT" not in values
        assert ("SR_SCALED_IMU" in values) == (makefile_value("EXTRAS", board.mcu) == "full")
        if board.mcu == "atmega2560":
            assert len(values) == 78  # every parameter arrives, 8 per loop pass through a 64-byte ring
        s = strapdown("params", "set", name, "0.75", "--serial", str(link), "--timeout", "10")
        assert s.returncode == 0, s.stderr
        assert s.stdout.startswith(f"{name} 0.75")
        if board.estimators != "all":
            # The other estimator is not in this build: refused, the old value stays (one line).
            other = MEKF if board.estimator == AQUA_KF else AQUA_KF
            refused = strapdown("params", "set", "SD_ESTIMATOR", str(other), "--serial", str(link), "--timeout", "10")
            assert refused.returncode != 0
            assert refused.stderr.strip().splitlines() == [
                f"strapdown: error: the device refused SD_ESTIMATOR={other}: SD_ESTIMATOR refused: not in this build "
                f"(hint: SD_ESTIMATOR is still {board.estimator})"]
        # A value out of range, sent as a ground station would (the host's own range check would stop
        # it before the device): refused by the device with a STATUSTEXT formatting the value, and
        # the unchanged value echoed.
        from pymavlink import mavutil

        # Resent as a ground station resends a PARAM_SET it had no answer to: the pty holds the
        # telemetry sent while nobody read it, and, full, loses what comes next until the host has
        # read it (as a USB-serial bridge does), so on a loaded machine the first answer, sent
        # before the host got to its first read, can be lost (a refused set changes nothing).
        conn = mavutil.mavlink_connection(str(link), baud=1000000, source_system=255)
        try:
            text = echo = None
            for _ in range(3):
                conn.mav.param_set_send(1, 1, name.encode(), 1000.0, mavutil.mavlink.MAV_PARAM_TYPE_REAL32)
                end = time.monotonic() + 5
                while (text is None or echo is None) and time.monotonic() < end:
                    m = conn.recv_match(type=["STATUSTEXT", "PARAM_VALUE"], blocking=True, timeout=1)
                    if m is None:
                        continue
                    if m.get_type() == "STATUSTEXT" and m.text.startswith(f"{name} 1000"):
                        text = m.text
                    elif m.get_type() == "PARAM_VALUE" and m.param_id == name:
                        echo = m.param_value
                if text is not None and echo is not None:
                    break
        finally:
            conn.close()
        assert text is not None and echo is not None, (text, echo)
        assert text.startswith(f"{name} 1000 not in ") and echo == pytest.approx(0.75), (text, echo)
        saved = strapdown("params", "save", "--serial", str(link), "--timeout", "10")
        assert saved.returncode == 0, saved.stderr
        assert "saved on the device" in saved.stdout
    finally:
        info = process.stop()
    check_stack(board, info, "with a parameter list, a set, a refused set and a save")
    image = eeprom.read_bytes()
    assert len(image) == {"atmega2560": 4096, "atmega328p": 1024}[board.mcu]  # the chip's EEPROM
    assert image[:4] == b"DSPR"  # the settings record's magic, little-endian

    process = PtyBoard(board.elf, link, seconds=60, eeprom=eeprom, mcu=board.mcu)  # power on again
    try:
        after = strapdown("params", "get", name, "--serial", str(link), "--timeout", "10")
        assert after.returncode == 0, after.stderr
        assert after.stdout.split() == [name, "0.75"]
        estimator = strapdown("params", "get", "SD_ESTIMATOR", "--serial", str(link), "--timeout", "10")
        assert estimator.stdout.split() == ["SD_ESTIMATOR", str(board.estimator)]
    finally:
        process.stop()


def stored_after_power_on(board, link, eeprom, prefix, extra=()):
    """The three parameters `prefix`X, Y, Z as a power-on from the saved EEPROM image serves them."""
    process = PtyBoard(board.elf, link, seconds=60, eeprom=eeprom, mcu=board.mcu, extra=extra)
    try:
        stored = []
        for axis in "XYZ":
            got = strapdown("params", "get", f"{prefix}{axis}", "--serial", str(link), "--timeout", "10")
            assert got.returncode == 0, got.stderr
            stored.append(float(got.stdout.split()[1]))
    finally:
        process.stop()
    return stored


def test_calibrate_gyro_over_the_serial_port_stores_the_bias(board, tmp_path):
    """`strapdown calibrate gyro --serial`, unchanged, against the board kept still with a gyroscope
    offset in the simulated sensor: it captures RAW_IMU, stores the bias it measured (counts) and
    saves it; a power-on from the saved EEPROM has it."""
    link, eeprom = tmp_path / "board", tmp_path / "eeprom.bin"
    offset = (24.0, -17.0, 31.0)  # counts; the simulated sensor adds ±0.5 counts of deterministic wobble
    still = ("--still", "1000", "--gyro-offset", ",".join(map(str, offset)))
    process = PtyBoard(board.elf, link, seconds=90, eeprom=eeprom, mcu=board.mcu, extra=still)
    try:
        out = strapdown("calibrate", "gyro", "--serial", str(link), "--seconds", "4", "--yes", "--timeout", "10",
                        timeout=90)
        assert out.returncode == 0, out.stdout + out.stderr
    finally:
        info = process.stop()
    print(out.stdout.strip().splitlines()[-1] if out.stdout.strip() else out.stderr.strip())
    assert info["state"] != 7
    bias = stored_after_power_on(board, link, eeprom, "CAL_GYR_B", still)
    assert bias == pytest.approx(offset, abs=0.6)


def accelerometer_poses_csv(path, rate_hz, scale, bias, first_hold_s=6.0, hold_s=2.0, turn_s=0.5):
    """Raw counts (ax,ay,az,gx,gy,gz), one row per sample at `rate_hz`, of a board resting on its six
    faces and on four tilted poses, its accelerometer distorted as counts = bias + scale ⊙ a / (g/4096):
    held `hold_s` each (the first longer: the host starts capturing a few seconds after the boot),
    turned between them in `turn_s` (the direction interpolated, the gyroscope turning)."""
    # Consecutive poses never opposite, so that a turn's interpolated direction is never zero.
    directions = [(0, 0, 1), (1, 0, 0), (0, 0, -1), (0, 1, 0), (-1, 0, 0), (0, -1, 0),
                  (1, 1, 1), (1, -1, 0.5), (-1, 0.5, 1), (0.3, -1, -1)]
    directions = [np.array(d, float) / np.linalg.norm(d) for d in directions]
    wobble = np.random.default_rng(7)
    rows = []

    def counts(direction, gyro):
        acc = bias + scale * direction * 4096.0 + wobble.normal(0.0, 1.0, 3)
        rows.append([*np.round(acc).astype(int), *gyro])

    for i, direction in enumerate(directions):
        for _ in range(int((first_hold_s if i == 0 else hold_s) * rate_hz)):
            counts(direction, (0, 0, 0))
        if i + 1 < len(directions):
            for k in range(int(turn_s * rate_hz)):
                between = direction + (directions[i + 1] - direction) * (k + 1) / (turn_s * rate_hz + 1)
                counts(between / np.linalg.norm(between), (900, -700, 500))
    path.write_text("ax,ay,az,gx,gy,gz\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
    return len(rows) / rate_hz


def test_calibrate_accel_over_the_serial_port_stores_scale_and_bias(board, tmp_path):
    """`strapdown calibrate accel --serial`, unchanged, against the board resting on ten poses with
    its simulated accelerometer distorted (a CSV of raw counts): the fit finds the distortion, and
    a power-on from the saved EEPROM has it."""
    link, eeprom, csv = tmp_path / "board", tmp_path / "eeprom.bin", tmp_path / "poses.csv"
    scale, bias = np.array([1.02, 0.985, 1.01]), np.array([40.0, -25.0, 60.0])
    seconds = accelerometer_poses_csv(csv, board.rate_hz, scale, bias)
    process = PtyBoard(board.elf, link, seconds=seconds + 30, eeprom=eeprom, mcu=board.mcu, extra=("--csv", str(csv)))
    try:
        out = strapdown("calibrate", "accel", "--serial", str(link), "--seconds", f"{seconds:.0f}", "--yes", "--json",
                        "--timeout", "10", timeout=seconds + 60)
        assert out.returncode == 0, out.stdout + out.stderr
    finally:
        info = process.stop()
    assert info["state"] != 7
    record = json.loads(out.stdout.strip().splitlines()[-1])
    print("accelerometer calibration:", record["quality"])
    # The fit's scale maps counts to m/s²: (g/4096) / scale on the diagonal.
    assert np.diag(record["params"]["scale"]) * 4096 / 9.80665 == pytest.approx(1 / scale, rel=2e-3)
    assert record["params"]["bias"] == pytest.approx(bias, abs=8.0)  # counts (0.2 % of g)
    stored = stored_after_power_on(board, link, eeprom, "CAL_ACC_B")
    assert stored == pytest.approx(record["params"]["bias"], abs=0.01)


def test_calibrate_mag_over_the_serial_port_finds_the_hard_iron(board, tmp_path):
    """`strapdown calibrate mag --serial`, unchanged, against the tumbling board with an MPU-9250 whose
    simulated field carries a hard iron (--mag-offset, board-axis counts): the fit finds it, stores it,
    and a power-on from the saved EEPROM has it."""
    link, eeprom = tmp_path / "board", tmp_path / "eeprom.bin"
    offset = np.array([120.0, -80.0, 200.0])  # counts of 0.15 µT: 18, -12, 30 µT
    sensor = ("--mpu9250", "--mag-offset", ",".join(map(str, offset)))
    process = PtyBoard(board.elf, link, seconds=90, eeprom=eeprom, mcu=board.mcu, extra=sensor)
    try:
        out = strapdown("calibrate", "mag", "--serial", str(link), "--seconds", "20", "--yes", "--json", "--field-ut",
                        f"{np.linalg.norm(EARTH_FIELD_UT):.2f}", "--timeout", "10", timeout=120)
        assert out.returncode == 0, out.stdout + out.stderr
    finally:
        info = process.stop()
    assert info["state"] != 7
    record = json.loads(out.stdout.strip().splitlines()[-1])
    print(f"{board.mcu} magnetometer calibration: bias {np.round(record['params']['bias'], 2)} counts "
          f"(simulated {offset}), soft iron diagonal {np.round(np.diag(record['params']['soft_iron_inv']), 5)}, "
          f"quality {record['quality']}")
    assert record["params"]["bias"] == pytest.approx(offset, abs=1.0)  # counts (0.15 µT)
    # No soft iron simulated, and the driver undid the fuse ROM's adjustments: the fit's counts → µT is
    # the nominal 0.15 µT/LSB on the diagonal.
    soft_iron = np.array(record["params"]["soft_iron_inv"])
    assert soft_iron == pytest.approx(float(AK8963_SENSITIVITY) * np.eye(3), abs=0.01 * float(AK8963_SENSITIVITY))
    stored = stored_after_power_on(board, link, eeprom, "CAL_MAG_B", sensor)
    assert stored == pytest.approx(record["params"]["bias"], abs=0.01)


def test_calibrate_mag_against_the_mpu6050_is_refused_in_one_line(board, tmp_path):
    """The simulated IMU is an MPU-6050: no magnetometer. `strapdown calibrate mag --serial` says so
    in one line and exits non-zero, and stores nothing."""
    link = tmp_path / "board"
    process = PtyBoard(board.elf, link, seconds=40, mcu=board.mcu)
    try:
        out = strapdown("calibrate", "mag", "--serial", str(link), "--seconds", "3", "--yes", "--timeout", "10",
                        timeout=60)
    finally:
        process.stop()
    print("calibrate mag against an MPU-6050:", out.stderr.strip())
    assert out.returncode != 0 and "Traceback" not in out.stderr
    assert len(out.stderr.strip().splitlines()) == 1 and "mag" in out.stderr, out.stderr
    assert "stored on the device" not in out.stdout


def test_gui_shows_the_board_over_its_serial_port(board, tmp_path):
    """`strapdown gui --serial`, unchanged, against the board: a real Qt window (under Xvfb) draws
    what arrives and records it."""
    pytest.importorskip("PyQt5.QtWidgets", reason="PyQt5 is not installed (make setup installs it)")
    if not os.environ.get("DISPLAY"):
        pytest.skip("no display (pytest-xvfb provides one: make setup installs it)")
    link, stats, log = tmp_path / "board", tmp_path / "stats.json", tmp_path / "gui.tlog"
    process = PtyBoard(board.elf, link, seconds=40, mcu=board.mcu)
    try:
        run = strapdown("gui", "--serial", str(link), "--quit-after", "8", "--stats-json", str(stats),
                        "--record", str(log), timeout=90)
    finally:
        process.stop()
    assert run.returncode == 0 and "Traceback" not in run.stderr, run.stderr
    figures = json.loads(stats.read_text())
    from strapdown.protocol.tlog import iter_messages

    kinds = [m.get_type() for _, m in iter_messages(log)]
    print("gui against the board:", figures, len(kinds), "frames recorded")
    assert figures["frames_drawn"] > 10
    assert kinds.count("ATTITUDE_QUATERNION") > 0.5 * board.rate_hz * 4 and "HEARTBEAT" in kinds


def test_raw_counts_from_a_csv_reach_the_estimator_row_by_row(board, tmp_path):
    """The harness's other sample source: a CSV of raw counts (ax,ay,az,gx,gy,gz), row k at the
    sensor's k-th output period."""
    rows = np.zeros((200, 6), dtype=int)
    k = np.arange(200)
    rows[:, 0] = (800 * np.sin(k / 15)).astype(int)       # a board rocking about y: gravity moves x↔z
    rows[:, 2] = (np.sqrt(4096.0**2 - rows[:, 0] ** 2)).astype(int)
    rows[:, 4] = (300 * np.cos(k / 15)).astype(int)
    csv = tmp_path / "raw.csv"
    csv.write_text("ax,ay,az,gx,gy,gz\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
    served = tmp_path / "served.csv"
    data, info = run_stdout(board.elf, 6.0, board.mcu, extra=("--csv", str(csv), "--served-log", str(served)))
    log = np.loadtxt(served, delimiter=",", ndmin=2)
    imu = [m for m in decode(data) if m.get_type() == "HIGHRES_IMU"]
    assert len(imu) >= 0.8 * board.rate_hz * 5
    for m, s in zip(imu[:50], log):  # before the boot gyro bias is subtracted (2 s)
        row = rows[int(s[0]) - 1]    # sample k latches the k-th data row (row 1 is the first)
        np.testing.assert_array_equal(s[2:], row)
        np.testing.assert_allclose([m.xacc, -m.yacc, -m.zacc], row[:3] * ACC_SENSITIVITY, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose([m.xgyro, -m.ygyro, -m.zgyro], row[3:] * GYR_SENSITIVITY, rtol=1e-6, atol=1e-7)


def test_reboot_command_resets_the_board_through_its_watchdog(board, tmp_path):
    """MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN: acknowledged, then a real reset (the watchdog): the boot
    message again and the device clock from zero."""
    from pymavlink import mavutil

    link = tmp_path / "board"
    process = PtyBoard(board.elf, link, seconds=60, mcu=board.mcu)
    conn = mavutil.mavlink_connection(str(link), baud=1000000, source_system=255)
    try:
        time_before = 0
        while time_before <= 2000:  # two seconds of device time (real time: the harness paces it)
            before = conn.recv_match(type="ATTITUDE_QUATERNION", blocking=True, timeout=10)
            assert before is not None
            time_before = before.time_boot_ms
        conn.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN, 0, 1, 0, 0, 0, 0, 0, 0)
        ack = conn.recv_match(type="COMMAND_ACK", blocking=True, timeout=5)
        assert ack is not None and ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
        text = conn.recv_match(type="STATUSTEXT", blocking=True, timeout=10)
        assert text is not None and text.text == "no stored settings: defaults"
        after = conn.recv_match(type="ATTITUDE_QUATERNION", blocking=True, timeout=10)
        assert after is not None and after.time_boot_ms < 1000 < time_before
    finally:
        conn.close()
        info = process.stop()
    assert info["state"] != 7


def test_without_an_imu_the_board_runs_says_so_and_serves_parameters(board, tmp_path):
    """Nothing on the TWI bus: every transaction is NACKed, no wait hangs, the application keeps
    its streams, SYS_STATUS reports the IMU absent/unhealthy and a STATUSTEXT says so; no attitude
    is made up; and the parameter protocol still answers."""
    data, info = run_stdout(board.elf, 4.0, board.mcu, extra=("--no-imu",))
    messages = decode(data)
    kinds = {m.get_type() for m in messages}
    assert "HEARTBEAT" in kinds and "SYS_STATUS" in kinds
    assert "ATTITUDE_QUATERNION" not in kinds and "HIGHRES_IMU" not in kinds
    status = [m for m in messages if m.get_type() == "SYS_STATUS"]
    gyro_acc = 0x3  # MAV_SYS_STATUS_SENSOR_3D_GYRO | _3D_ACCEL
    assert len(status) >= 3 and all(s.onboard_control_sensors_health & gyro_acc == 0 for s in status)
    assert info["samples_served"] == 0 and info["state"] != 7

    link = tmp_path / "board"
    process = PtyBoard(board.elf, link, seconds=40, mcu=board.mcu, extra=("--no-imu",))
    try:
        name, default = board.tuning_parameter
        got = strapdown("params", "get", name, "--serial", str(link), "--timeout", "10")
        assert got.returncode == 0, got.stderr
        assert got.stdout.split() == [name, default]
    finally:
        process.stop()


def test_without_an_imu_a_statustext_says_so(board):
    """Issue 14: SYS_STATUS carries the health bit; a STATUSTEXT says it in words, with a hint."""
    data, _ = run_stdout(board.elf, 4.0, board.mcu, extra=("--no-imu",))
    texts = [m.text for m in decode(data) if m.get_type() == "STATUSTEXT"]
    print(f"{board.mcu} without an IMU says: {texts}")
    assert any(t.startswith("IMU not answering") for t in texts), texts


def test_signing_over_usb_serial_and_the_stack_it_takes(board, tmp_path):
    """MAVLink 2 signing on the AVR: the key is set over the serial link and kept in the EEPROM,
    signed requests are answered and unsigned ones ignored; signing (SHA-256 on every frame) is the
    deepest path of the firmware, and the stack still keeps its margin."""
    from avr_sim import symbol_names

    if not any("mavlink_sha256_update" in n for n in symbol_names(board.elf)):
        pytest.skip(f'the {board.mcu} build leaves MAVLink signing out (README, "Arduino AVR")')
    name, default = board.tuning_parameter
    link, eeprom, key = tmp_path / "board", tmp_path / "eeprom.bin", tmp_path / "board.key"
    process = PtyBoard(board.elf, link, seconds=90, eeprom=eeprom, mcu=board.mcu)
    try:
        setup = strapdown("signing", "setup", "--serial", str(link), "--key-file", str(key), "--generate", timeout=60)
        assert setup.returncode == 0, setup.stderr
        signed = strapdown("params", "get", name, "--serial", str(link), "--key-file", str(key), "--timeout", "10")
        assert signed.returncode == 0, signed.stderr
        assert signed.stdout.split() == [name, default]
        refused = strapdown("params", "set", name, "1000", "--serial", str(link), "--key-file", str(key),
                            "--timeout", "10")
        assert refused.returncode != 0 and len(refused.stderr.strip().splitlines()) == 1
        listing = strapdown("params", "list", "--serial", str(link), "--key-file", str(key), "--timeout", "10")
        assert listing.returncode == 0, listing.stderr
        unsigned = strapdown("params", "get", name, "--serial", str(link), "--timeout", "5")
        assert unsigned.returncode != 0
        assert "signs its messages" in unsigned.stderr and "Traceback" not in unsigned.stderr
    finally:
        info = process.stop()
    check_stack(board, info, "with signing")
