"""The Arduino AVR firmware (ATmega2560, AQUA-KF) run instruction by instruction on simavr, with a
simulated MPU-6050 on its TWI bus and its USART0 on a pseudo-terminal or a pipe
(tests/avr/sim/avr_board_sim.c): the host app talks to it as to a board on USB, its attitude is
the native float AQUA-KF's on the same samples, and settings saved over the link survive a restart
in the emulated EEPROM. Skipped, with the reason, without avr-gcc or simavr (`make test-avr`)."""

import math

import numpy as np
import pytest

from strapdown import _core

from avr_sim import F_CPU, MCU, PtyBoard, board_elf, build, decode, dialect_stream_request, run_stdout, sizes, strapdown

RATE_HZ = 25  # the board's default estimator rate (arduino_avr_board.cpp)
ACC_SENSITIVITY = 9.80665 / 4096  # ±8 g (Mpu6050Settings default), MPU-6050 register map 4.17
GYR_SENSITIVITY = math.radians(1 / 32.8)  # ±1000 °/s, register map 4.19
# AKF_ACC_NOISE's default as the firmware's own parameter struct has it (aqua_kalman_filter.hpp),
# printed as `strapdown params` prints a float32.
AKF_ACC_NOISE_DEFAULT = f"{_core.AquaKalmanFilterParameters().accelerometer_noise:g}"


def angle_between(p, q):
    """The rotation angle between two attitudes, degrees, exact for small angles (the vector part
    of p* ⊗ q, in double; arccos of a float32 dot product would be quantised to ~0.03°)."""
    w = p[0] * q[0] + p[1:] @ q[1:]
    v = p[0] * q[1:] - q[0] * p[1:] - np.cross(p[1:], q[1:])
    return np.degrees(2 * np.arctan2(np.linalg.norm(v), abs(w)))


@pytest.fixture(scope="module")
def elf():
    return board_elf()


@pytest.fixture(scope="module")
def run(elf, tmp_path_factory):
    """Twelve simulated seconds from power-on: 2.5 s still, then tumbling; every byte of USART0. The
    host's request for the dialect's estimator status is there from the start, as a host sends it."""
    served = tmp_path_factory.mktemp("avr") / "served.csv"
    data, info = run_stdout(elf, 12.0, extra=("--served-log", str(served)), send=dialect_stream_request())
    raw = np.loadtxt(served, delimiter=",", ndmin=2)
    return decode(data), info, raw


def test_firmware_fits_the_mega_with_stack_to_spare(elf, run):
    flash, ram = sizes(elf)
    _, info, _ = run
    print(f"ATmega2560: flash {flash} B of 262144, static RAM {ram} B of 8192, stack peak {info['stack_bytes']} B, "
          f"{info['stack_free_bytes']} B never touched")
    assert flash < 256 * 1024 - 8 * 1024  # the Mega's bootloader takes the top 8 KB
    assert info["state"] != 7, "the firmware crashed"
    # The deepest the stack went stayed above the static data, with a margin for what the run did
    # not exercise (a refused parameter, a parameter list): measured by the SP trace.
    assert info["stack_free_bytes"] >= 96


def test_boot_streams_and_estimator_rate(run):
    messages, info, raw = run
    counts = {}
    for m in messages:
        counts[m.get_type()] = counts.get(m.get_type(), 0) + 1
    texts = [m.text for m in messages if m.get_type() == "STATUSTEXT"]
    assert texts[0] == "no stored settings: defaults"
    assert any(t.startswith("gyro bias measured") for t in texts), texts  # still for the first 2.5 s
    assert counts["HEARTBEAT"] >= 11
    # One attitude per sample the firmware read, at 25 Hz for ~11.8 s after the boot (the last one
    # served may still be in the estimator when the run ends).
    assert counts["ATTITUDE_QUATERNION"] == counts["HIGHRES_IMU"]
    assert len(raw) - 1 <= counts["HIGHRES_IMU"] <= len(raw)
    assert len(raw) >= 0.9 * RATE_HZ * 11.5
    status = [m for m in messages if m.get_type() == "STRAPDOWN_ESTIMATOR_STATUS"]
    assert status and all(s.estimator == 1 for s in status)  # AQUA-KF
    cycles = np.median([s.execution_time for s in status[5:]]) * F_CPU * 1e-6
    print(f"AQUA-KF update on the ATmega2560, firmware-timed: {cycles:.0f} cycles = {cycles / F_CPU * 1e3:.1f} ms")
    assert 1e5 < cycles < 0.9 * F_CPU / RATE_HZ  # it keeps 25 Hz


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


def test_attitude_equals_the_native_float_aqua_kf_on_the_same_samples(run):
    from strapdown import _core

    messages, _, _ = run
    imu = [m for m in messages if m.get_type() == "HIGHRES_IMU"]
    att = [m for m in messages if m.get_type() == "ATTITUDE_QUATERNION"]
    f = _core.AquaKalmanFilter()  # float, the same core code compiled natively
    offline, stamps, t_prev = [], [], None
    for m in imu:
        acc = np.array([m.xacc, -m.yacc, -m.zacc])  # FRD → the board's FLU
        gyr = np.array([m.xgyro, -m.ygyro, -m.zgyro])
        # Δt as the firmware computes it: float(µs) * 1e-6f; the first step's is the nominal period
        dt = np.float32(1.0 / RATE_HZ) if t_prev is None else np.float32(m.time_usec - t_prev) * np.float32(1e-6)
        t_prev = m.time_usec
        f.update(gyr, acc, None, float(dt))
        offline.append(f.quaternion)
        stamps.append(m.time_usec)
    frames = _core.encode_attitude_frames(np.array(stamps, dtype=np.uint64), np.zeros((len(stamps), 3)),
                                          np.array(offline), np.zeros((len(stamps), 3)))
    expected = [m for m in decode(frames) if m.get_type() == "ATTITUDE_QUATERNION"]
    assert len(expected) == len(att) > 250
    errors = []
    for m, e in zip(att, expected):
        assert m.time_boot_ms == e.time_boot_ms
        errors.append(angle_between(np.array([m.q1, m.q2, m.q3, m.q4]), np.array([e.q1, e.q2, e.q3, e.q4])))
    errors = np.array(errors)
    print(f"AVR vs native float AQUA-KF, degrees: median {np.median(errors):.2e}, max {errors.max():.2e}")
    # Same code, same float32 arithmetic; only libm differs (avr-libc's sqrt/sin/cos/atan2/exp against
    # glibc's float ones, an ulp or so) and the order of some sums: float32 roundings (1e-7 rad =
    # 6e-6 degrees each) grown over ~300 steps. Tolerance: 1e-3 degrees at the median, 1e-2 at worst.
    assert np.median(errors) < 1e-3
    assert errors.max() < 1e-2


def test_host_records_the_board_over_its_serial_port(elf, tmp_path):
    link = tmp_path / "board"
    board = PtyBoard(elf, link, seconds=40)
    try:
        log = tmp_path / "avr.tlog"
        rec = strapdown("record", "--serial", str(link), "--out", str(log), "--duration", "6", timeout=60)
        assert rec.returncode == 0, rec.stderr
    finally:
        info = board.stop()
    from strapdown.protocol.tlog import read_tlog

    counts = {}
    for record in read_tlog(log).records:
        for m in decode(record.frame):
            counts[m.get_type()] = counts.get(m.get_type(), 0) + 1
    print("recorded:", counts, "|", rec.stdout.strip())
    assert counts.get("HEARTBEAT", 0) >= 4
    assert counts.get("ATTITUDE_QUATERNION", 0) >= 0.8 * RATE_HZ * 5
    assert counts.get("SYS_STATUS", 0) >= 4
    assert info["state"] != 7


def test_parameters_set_over_the_link_survive_a_restart_in_the_eeprom(elf, tmp_path):
    link, eeprom = tmp_path / "board", tmp_path / "eeprom.bin"
    board = PtyBoard(elf, link, seconds=60, eeprom=eeprom)
    try:
        listing = strapdown("params", "list", "--serial", str(link), "--timeout", "10")
        assert listing.returncode == 0, listing.stderr
        values = dict(line.split() for line in listing.stdout.splitlines())
        assert len(values) == 79  # every parameter arrives, 8 per loop pass through a 128-byte ring
        assert values["AKF_ACC_NOISE"] == AKF_ACC_NOISE_DEFAULT and values["SD_ESTIMATOR"] == "1"
        assert values["SD_RATE_HZ"] == "25"
        s = strapdown("params", "set", "AKF_ACC_NOISE", "0.75", "--serial", str(link), "--timeout", "10")
        assert s.returncode == 0, s.stderr
        assert s.stdout.startswith("AKF_ACC_NOISE 0.75")
        # The MEKF is not in the AVR build: refused, the old value stays (one line, no traceback).
        refused = strapdown("params", "set", "SD_ESTIMATOR", "0", "--serial", str(link), "--timeout", "10")
        assert refused.returncode != 0
        assert refused.stderr.strip().splitlines() == [
            "strapdown: error: the device refused SD_ESTIMATOR=0: SD_ESTIMATOR refused: not in this build "
            "(hint: SD_ESTIMATOR is still 1)"]
        saved = strapdown("params", "save", "--serial", str(link), "--timeout", "10")
        assert saved.returncode == 0, saved.stderr
        assert "saved on the device" in saved.stdout
    finally:
        info = board.stop()
    # The parameter protocol's deeper paths (a refused set, its STATUSTEXT) also stayed clear of
    # the static data.
    print(f"stack peak with parameter traffic: {info['stack_bytes']} B, {info['stack_free_bytes']} B never touched")
    assert info["state"] != 7 and info["stack_free_bytes"] >= 96
    image = eeprom.read_bytes()
    assert len(image) == 4096 and image[:4] == b"DSPR"  # the settings record's magic, little-endian

    board = PtyBoard(elf, link, seconds=60, eeprom=eeprom)  # power on again
    try:
        after = strapdown("params", "get", "AKF_ACC_NOISE", "--serial", str(link), "--timeout", "10")
        assert after.returncode == 0, after.stderr
        assert after.stdout.split() == ["AKF_ACC_NOISE", "0.75"]
        estimator = strapdown("params", "get", "SD_ESTIMATOR", "--serial", str(link), "--timeout", "10")
        assert estimator.stdout.split() == ["SD_ESTIMATOR", "1"]
    finally:
        board.stop()


def test_the_uno_does_not_fit_and_the_build_says_so_in_one_line():
    """ATmega328P: 32 KB of flash, 2 KB of RAM. The firmware is measured (linked with raised
    region sizes, never run) and the real link fails with the linker's one-line reason."""
    build("board", "atmega328p", MEASURE_ONLY=1)
    from avr_sim import BUILD

    flash, ram = sizes(BUILD / "atmega328p-measure-only" / "strapdown-board.elf")
    print(f"ATmega328P would need flash {flash} B of 32768, static RAM {ram} B of 2048")
    # Its static RAM fits now (constant data in flash, no mavlink_message_t buffers: 1.8 KB with
    # AQUA-KF, without signing), the flash does not, while the estimator core is as large as it is.
    assert flash > 32 * 1024


def test_raw_counts_from_a_csv_reach_the_estimator_row_by_row(elf, tmp_path):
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
    data, info = run_stdout(elf, 6.0, extra=("--csv", str(csv), "--served-log", str(served)))
    log = np.loadtxt(served, delimiter=",", ndmin=2)
    imu = [m for m in decode(data) if m.get_type() == "HIGHRES_IMU"]
    assert len(imu) >= 100
    for m, s in zip(imu[:50], log):  # before the boot gyro bias is subtracted (2 s)
        row = rows[int(s[0]) - 1]    # sample k latches the k-th data row (row 1 is the first)
        np.testing.assert_array_equal(s[2:], row)
        np.testing.assert_allclose([m.xacc, -m.yacc, -m.zacc], row[:3] * ACC_SENSITIVITY, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose([m.xgyro, -m.ygyro, -m.zgyro], row[3:] * GYR_SENSITIVITY, rtol=1e-6, atol=1e-7)


def test_reboot_command_resets_the_board_through_its_watchdog(elf, tmp_path):
    """MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN: acknowledged, then a real reset (the watchdog): the boot
    message again and the device clock from zero."""
    from pymavlink import mavutil

    link = tmp_path / "board"
    board = PtyBoard(elf, link, seconds=60)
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
        info = board.stop()
    assert info["state"] != 7


def test_without_an_imu_the_board_runs_and_says_so(elf):
    """Nothing on the TWI bus: every transaction is NACKed, no wait hangs, the application keeps
    its streams and SYS_STATUS reports the IMU absent/unhealthy; no attitude is made up."""
    data, info = run_stdout(elf, 4.0, extra=("--no-imu",))
    messages = decode(data)
    kinds = {m.get_type() for m in messages}
    assert "HEARTBEAT" in kinds and "SYS_STATUS" in kinds
    assert "ATTITUDE_QUATERNION" not in kinds and "HIGHRES_IMU" not in kinds
    status = [m for m in messages if m.get_type() == "SYS_STATUS"]
    gyro_acc = 0x3  # MAV_SYS_STATUS_SENSOR_3D_GYRO | _3D_ACCEL
    assert len(status) >= 3 and all(s.onboard_control_sensors_health & gyro_acc == 0 for s in status)
    assert info["samples_served"] == 0 and info["state"] != 7


def test_signing_over_usb_serial_and_the_stack_it_takes(elf, tmp_path):
    """MAVLink 2 signing on the AVR: the key is set over the serial link and kept in the EEPROM,
    signed requests are answered and unsigned ones ignored; signing (SHA-256 on every frame) is the
    deepest path of the firmware, and the stack still stays clear of the static data."""
    link, eeprom, key = tmp_path / "board", tmp_path / "eeprom.bin", tmp_path / "board.key"
    board = PtyBoard(elf, link, seconds=90, eeprom=eeprom)
    try:
        setup = strapdown("signing", "setup", "--serial", str(link), "--key-file", str(key), "--generate", timeout=60)
        assert setup.returncode == 0, setup.stderr
        signed = strapdown("params", "get", "AKF_ACC_NOISE", "--serial", str(link), "--key-file", str(key),
                           "--timeout", "10")
        assert signed.returncode == 0, signed.stderr
        assert signed.stdout.split() == ["AKF_ACC_NOISE", AKF_ACC_NOISE_DEFAULT]
        refused = strapdown("params", "set", "AKF_ACC_NOISE", "1000", "--serial", str(link), "--key-file", str(key),
                            "--timeout", "10")
        assert refused.returncode != 0 and len(refused.stderr.strip().splitlines()) == 1
        listing = strapdown("params", "list", "--serial", str(link), "--key-file", str(key), "--timeout", "10")
        assert len(listing.stdout.splitlines()) == 79, listing.stderr
        unsigned = strapdown("params", "get", "AKF_ACC_NOISE", "--serial", str(link), "--timeout", "5")
        assert unsigned.returncode != 0
        assert "signs its messages" in unsigned.stderr and "Traceback" not in unsigned.stderr
    finally:
        info = board.stop()
    print(f"stack peak with signing: {info['stack_bytes']} B, {info['stack_free_bytes']} B never touched")
    assert info["state"] != 7 and info["stack_free_bytes"] >= 96
