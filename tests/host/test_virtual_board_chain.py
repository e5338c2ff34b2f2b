"""End to end with real parts: the virtual board (the firmware compiled for Linux) streams over a
real UDP socket, `strapdown record` writes a tlog, and what was logged is checked against the same
C++ estimator run offline on the logged sensor data."""

import socket
import subprocess
import sys
import time

import numpy as np
import pytest

from strapdown import _core
from strapdown.protocol.session import Session
from strapdown.protocol.tlog import read_tlog
from boards import BOARD, free_udp_port


def strapdown(*args, **kw):
    return subprocess.run([sys.executable, "-m", "strapdown", *args], capture_output=True, text=True, timeout=120, **kw)


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """Two seconds of the virtual board at 200 Hz, recorded by `strapdown record` over UDP."""
    log = tmp_path_factory.mktemp("chain") / "board.tlog"
    port = free_udp_port()
    recorder = subprocess.Popen([sys.executable, "-m", "strapdown", "record", "--udp", f"127.0.0.1:{port}",
                                 "--out", str(log), "--duration", "4"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True)
    listening = recorder.stderr.readline()  # "recording UDP …": the recorder is listening before the board starts
    sim = strapdown("sim", "--udp", f"127.0.0.1:{port}", "--duration", "2", "--seed", "7")
    out, err = recorder.communicate(timeout=60)
    err = listening + err
    assert sim.returncode == 0, sim.stderr
    assert recorder.returncode == 0, err
    return log, out


def test_record_reports_no_loss_at_the_default_rate(recorded):
    log, summary = recorded
    assert "0 frames lost, 0 bad frames" in summary
    session = Session()
    counts = {}
    for record in read_tlog(log).records:
        for msg in session.feed(record.frame):
            counts[msg.get_type()] = counts.get(msg.get_type(), 0) + 1
    assert session.stats.frames_lost == 0
    assert counts["ATTITUDE_QUATERNION"] == counts["HIGHRES_IMU"] == 400
    assert counts["HEARTBEAT"] >= 2
    # The recorder asked for the dialect's stream on the first HEARTBEAT: 10 Hz from then on.
    assert 15 <= counts["STRAPDOWN_ESTIMATOR_STATUS"] <= 21


def test_logged_attitude_equals_the_estimator_run_offline_on_the_logged_sensors(recorded):
    log, _ = recorded
    imu, att = [], {}
    session = Session()
    for record in read_tlog(log).records:
        for msg in session.feed(record.frame):
            if msg.get_type() == "HIGHRES_IMU":
                imu.append(msg)
            elif msg.get_type() == "ATTITUDE_QUATERNION":
                att[msg.time_boot_ms] = msg
    f = _core.MultiplicativeKalmanFilter()  # float, like the board
    t_prev = None
    offline, stamps = [], []
    for m in imu:
        # HIGHRES_IMU is FRD and gauss; the estimator works in the board frame (FLU) and µT.
        acc = np.array([m.xacc, -m.yacc, -m.zacc])
        gyr = np.array([m.xgyro, -m.ygyro, -m.zgyro])
        mag = np.array([m.xmag, -m.ymag, -m.zmag]) * 100.0
        dt = 0.005 if t_prev is None else (m.time_usec - t_prev) * 1e-6
        t_prev = m.time_usec
        f.update(gyr, acc, mag, dt)
        offline.append(f.quaternion)
        stamps.append(m.time_usec)
    # Through the firmware's own frame packer, so the NED/FRD conversion is the same code.
    frames = _core.encode_attitude_frames(np.array(stamps, dtype=np.uint64), np.zeros((len(stamps), 3)),
                                          np.array(offline), np.zeros((len(stamps), 3)))
    expected = {m.time_boot_ms: m for m in Session().feed(frames) if m.get_type() == "ATTITUDE_QUATERNION"}
    assert len(expected) == len(att) == 400
    errors = []
    for key in sorted(att):
        m, e = att[key], expected[key]
        # Each quaternion normalised in double first: float32 components leave |q|² = 1 ± 1e-7,
        # which arccos of the raw dot product would read as up to 0.05° of rotation.
        a = np.array([m.q1, m.q2, m.q3, m.q4], dtype=np.float64)
        b = np.array([e.q1, e.q2, e.q3, e.q4], dtype=np.float64)
        dot = abs(a @ b) / (np.linalg.norm(a) * np.linalg.norm(b))
        errors.append(np.degrees(2 * np.arccos(min(1.0, dot))))
    errors = np.array(errors)
    print("offline vs logged attitude, degrees: median %.2e, max %.2e" % (np.median(errors), errors.max()))
    # HIGHRES_IMU carries the field in gauss (float): µT → gauss → µT can change its last bit,
    # and that is the only difference between the two runs.
    assert np.median(errors) < 0.01
    assert errors.max() < 0.2


def test_pymavlink_reads_our_udp_stream_and_the_board_answers_commands():
    from pymavlink import mavutil

    port = free_udp_port()
    conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255)
    board = subprocess.Popen([str(BOARD), "--udp", f"127.0.0.1:{port}", "--duration", "8"], stderr=subprocess.PIPE)
    try:
        hb = conn.wait_heartbeat(timeout=10)
        assert hb is not None and hb.get_srcSystem() == 1
        assert conn.recv_match(type="RAW_IMU", blocking=True, timeout=0.5) is None  # off by default
        conn.mav.command_long_send(1, 1, mavutil.mavlink.MAV_CMD_SET_MESSAGE_INTERVAL, 0,
                                   mavutil.mavlink.MAVLINK_MSG_ID_RAW_IMU, 20000, 0, 0, 0, 0, 0)
        ack = conn.recv_match(type="COMMAND_ACK", blocking=True, timeout=5)
        assert ack is not None and ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED
        raw = [conn.recv_match(type="RAW_IMU", blocking=True, timeout=5) for _ in range(10)]
        assert all(r is not None for r in raw)
        times = [r.time_usec for r in raw]
        assert np.median(np.diff(times)) == pytest.approx(20000, abs=5000)  # 50 Hz as asked
        conn.mav.timesync_send(0, 123456789)
        sync = conn.recv_match(type="TIMESYNC", blocking=True, timeout=5)
        assert sync is not None and sync.ts1 == 123456789 and sync.tc1 > 0
    finally:
        board.terminate()
        board.wait(timeout=10)
        conn.close()


def test_record_errors_are_one_line(tmp_path):
    port = free_udp_port()
    out = strapdown("record", "--udp", f"127.0.0.1:{port}", "--out", str(tmp_path / "x.tlog"), "--duration", "0.5")
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "nothing received on UDP" in out.stderr and "hint:" in out.stderr
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as busy:
        busy.bind(("127.0.0.1", 0))
        taken = busy.getsockname()[1]
        out = strapdown("record", "--udp", f"127.0.0.1:{taken}", "--out", str(tmp_path / "y.tlog"), "--duration", "0.5")
        assert out.returncode == 2 and f"UDP port {taken} is busy" in out.stderr
    out = strapdown("record", "--udp", "127.0.0.1:notaport", "--out", str(tmp_path / "z.tlog"))
    assert out.returncode == 2 and "not a number" in out.stderr
