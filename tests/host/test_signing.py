"""MAVLink 2 signing end to end: the key set over the (virtual) USB serial port only, kept in the
board's storage; then over UDP, unsigned and replayed requests are refused and counted."""

import os
import stat
import subprocess
import sys
import time

import pytest

from strapdown.signing import load_key
from boards import BOARD, free_udp_port

mavutil = pytest.importorskip("pymavlink.mavutil")


def wait(conn, kind, timeout=5.0, where=None):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        msg = conn.recv_match(blocking=True, timeout=0.3)
        if msg is not None and msg.get_type() == kind and (where is None or where(msg)):
            return msg
    return None


@pytest.fixture
def keyed_storage(tmp_path):
    """A board's storage with a signing key in it, set through `strapdown signing setup` over the pty."""
    storage, tty, key_file = tmp_path / "board.bin", tmp_path / "tty", tmp_path / "board.key"
    board = subprocess.Popen([str(BOARD), "--pty-link", str(tty), "--storage", str(storage), "--duration", "30"],
                             stderr=subprocess.DEVNULL)
    try:
        for _ in range(100):
            if tty.exists():
                break
            time.sleep(0.05)
        out = subprocess.run([sys.executable, "-m", "strapdown", "signing", "setup", "--serial", str(tty),
                              "--key-file", str(key_file), "--generate"], capture_output=True, text=True, timeout=60)
        assert out.returncode == 0, out.stderr
        assert "signing on, key saved" in out.stdout
    finally:
        board.terminate()
        board.wait(timeout=10)
    assert stat.S_IMODE(os.stat(key_file).st_mode) == 0o600
    return storage, load_key(key_file)


def test_signed_requests_pass_unsigned_and_replayed_ones_do_not(keyed_storage):
    storage, key = keyed_storage
    port = free_udp_port()
    conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255)
    board = subprocess.Popen([str(BOARD), "--udp", f"127.0.0.1:{port}", "--storage", str(storage), "--duration", "30"],
                             stderr=subprocess.DEVNULL)
    try:
        hb = wait(conn, "HEARTBEAT", 10)
        assert hb is not None and hb.get_header().incompat_flags & 1  # the board signs what it sends
        unsigned = mavutil.mavlink.MAVLink(None, srcSystem=255, srcComponent=190)

        def param(name):
            conn.mav.param_request_read_send(1, 1, name.encode(), -1)
            return wait(conn, "PARAM_VALUE", 3, lambda m: m.param_id == name)

        # Unsigned: no answer at all, the value stays.
        conn.write(unsigned.param_set_encode(1, 1, b"MEKF_ACC_TAU", 9.0, 9).pack(unsigned))
        conn.write(unsigned.param_request_read_encode(1, 1, b"MEKF_ACC_TAU", -1).pack(unsigned))
        assert wait(conn, "PARAM_VALUE", 1.5) is None

        conn.setup_signing(key, sign_outgoing=True)
        assert param("MEKF_ACC_TAU").param_value == pytest.approx(3.0)
        signed_set = conn.mav.param_set_encode(1, 1, b"MEKF_ACC_TAU", 4.0, 9).pack(conn.mav)
        conn.write(signed_set)
        assert wait(conn, "PARAM_VALUE", 3, lambda m: m.param_id == "MEKF_ACC_TAU").param_value == pytest.approx(4.0)
        conn.mav.param_set_send(1, 1, b"MEKF_ACC_TAU", 5.0, 9)
        assert wait(conn, "PARAM_VALUE", 3).param_value == pytest.approx(5.0)
        conn.write(signed_set)  # the same signed frame again: a replay
        assert param("MEKF_ACC_TAU").param_value == pytest.approx(5.0)

        status = wait(conn, "SYS_STATUS", 3)
        assert status.errors_comm >= 3  # two unsigned frames and the replay, counted

        conn.mav.setup_signing_send(1, 1, bytes(32), 0)  # over UDP: refused, says so
        assert "only over USB serial" in wait(conn, "STATUSTEXT", 3, lambda m: "signing" in m.text).text
    finally:
        board.terminate()
        board.wait(timeout=10)
        conn.close()
