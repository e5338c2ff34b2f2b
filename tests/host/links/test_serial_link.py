"""The serial link against the virtual board's pseudo-terminal (a real pty, the real firmware):
recording, errors, and recovery when the port goes away and comes back."""

import subprocess
import sys
import time
from pathlib import Path

import pytest

from strapdown.errors import StrapdownError
from strapdown.links.serial_link import SerialLink, parse_serial_address
from strapdown.protocol.session import Session
from boards import BOARD, wait_until


def start_board(link_path, duration="30"):
    process = subprocess.Popen([str(BOARD), "--pty-link", str(link_path), "--duration", duration],
                               stderr=subprocess.DEVNULL)
    for _ in range(100):
        if Path(link_path).exists():
            return process
        time.sleep(0.05)
    process.kill()
    raise AssertionError("the virtual board did not create its pty")


def test_parse_serial_address():
    assert parse_serial_address("/dev/ttyUSB0") == ("/dev/ttyUSB0", 921600)
    assert parse_serial_address("/dev/ttyUSB0:115200") == ("/dev/ttyUSB0", 115200)


def test_record_over_the_pty(tmp_path):
    tty = tmp_path / "tty"
    board = start_board(tty)
    try:
        out = subprocess.run([sys.executable, "-m", "strapdown", "record", "--serial", str(tty), "--out",
                              str(tmp_path / "s.tlog"), "--duration", "1.5"], capture_output=True, text=True, timeout=60)
    finally:
        board.terminate()
        board.wait(timeout=10)
    assert out.returncode == 0, out.stderr
    assert "0 frames lost, 0 bad frames; devices [1]" in out.stdout


def test_a_missing_port_is_one_clear_error(tmp_path):
    with pytest.raises(StrapdownError, match="no serial port"):
        SerialLink(str(tmp_path / "ttyNOPE"), 115200, lambda data, t: None)


def test_the_link_recovers_when_the_port_disappears_and_returns(tmp_path):
    tty = tmp_path / "tty"
    session = Session()
    states = []
    board = start_board(tty)
    link = SerialLink(str(tty), 921600, lambda data, t: session.feed(data), on_state=states.append).start()
    try:
        assert wait_until(lambda: session.stats.messages > 50)
        board.terminate()  # unplugged
        board.wait(timeout=10)
        assert wait_until(lambda: link.state == "disconnected")
        before = session.stats.messages
        board = start_board(tty)  # plugged in again (same name, a new pty behind it)
        assert wait_until(lambda: link.state == "connected" and session.stats.messages > before + 50)
        assert states == ["disconnected", "connected"] and link.reconnects == 1
    finally:
        link.close()
        board.terminate()
        board.wait(timeout=10)
