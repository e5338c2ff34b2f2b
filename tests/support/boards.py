"""Helpers of the tests that run the virtual board and real sockets."""

import socket
import sys
import time
from pathlib import Path

BOARD = Path(sys.executable).parent / "strapdown-virtual-board"


def free_port(kind=socket.SOCK_DGRAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def free_udp_port() -> int:
    return free_port(socket.SOCK_DGRAM)


def wait_until(predicate, timeout=10.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def split_frames(data: bytes):
    """The MAVLink frames of a byte string that holds nothing else."""
    from strapdown.protocol.tlog import frame_length

    frames, i = [], 0
    while i < len(data):
        length = frame_length(data, i)
        frames.append(data[i : i + length])
        i += length
    return frames
