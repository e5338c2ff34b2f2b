"""Serial link (USB boards, Bluetooth SPP ports, the ESP-NOW gateway, the virtual board's pty).

Opened without toggling DTR/RTS, so boards whose reset is wired to them do not restart. When the
port disappears (cable pulled, board reset) the link says so and reopens it as soon as it is back.
"""

from __future__ import annotations

import errno
import os
from typing import Callable, Optional, Tuple

from ..errors import StrapdownError
from .reconnecting import ReconnectingLink

DEFAULT_BAUD = 921600


def parse_serial_address(text: str) -> Tuple[str, int]:
    """'PORT[:BAUD]' → (port, baud)."""
    port, sep, baud = text.rpartition(":")
    if not sep or not baud.isdigit():
        return text, DEFAULT_BAUD
    return port, int(baud)


def _open(port: str, baud: int):
    import serial

    s = serial.Serial()
    s.port = port
    s.baudrate = baud
    s.timeout = 0.1
    s.write_timeout = 0.5
    s.dtr = False  # applied on open: DTR and RTS stay as they are, the board is not reset
    s.rts = False
    s.exclusive = True
    s.open()
    return s


def _explain(port: str, exc: Exception) -> StrapdownError:
    number = getattr(exc, "errno", None)
    text = str(exc)
    if number == errno.ENOENT or "No such file" in text or "could not open port" in text and not os.path.exists(port):
        return StrapdownError(f"no serial port {port}", "is the board plugged in? `ls /dev/ttyUSB* /dev/ttyACM*` lists ports")
    if number == errno.EACCES or "Permission denied" in text:
        return StrapdownError(f"no permission to open {port}",
                              "add yourself to the dialout group: sudo usermod -aG dialout $USER, then log in again")
    if number in (errno.EBUSY, errno.EAGAIN) or "busy" in text.lower() or "lock" in text.lower():
        return StrapdownError(f"{port} is busy", "another program (a ground station, a serial monitor) has it open")
    return StrapdownError(f"cannot open {port}: {text}")


class SerialLink(ReconnectingLink):
    def __init__(self, port: str, baud: int, on_bytes: Callable[[bytes, float], None],
                 on_state: Optional[Callable[[str], None]] = None):
        self.port, self.baud = port, baud
        try:
            handle = _open(port, baud)
        except Exception as exc:  # pyserial raises SerialException or OSError
            raise _explain(port, exc) from None
        super().__init__(f"serial-{port}", on_bytes, on_state, handle)

    def _connect(self):
        return _open(self.port, self.baud)

    def _read(self, handle) -> bytes:
        return handle.read(4096)

    def _write(self, handle, data: bytes) -> None:
        handle.write(data)

    def _disconnect(self, handle) -> None:
        handle.close()
