"""Serial link (USB boards, Bluetooth SPP ports, the ESP-NOW gateway, the virtual board's pty).

Opened without toggling DTR/RTS, so boards whose reset is wired to them do not restart. When the
port disappears (cable pulled, board reset) the link says so and reopens it as soon as it is back.
"""

from __future__ import annotations

import errno
import os
import threading
import time
from typing import Callable, Optional, Tuple

from ..errors import StrapdownError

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


class SerialLink:
    def __init__(self, port: str, baud: int, on_bytes: Callable[[bytes, float], None],
                 on_state: Optional[Callable[[str], None]] = None):
        self.port, self.baud = port, baud
        self._on_bytes = on_bytes
        self._on_state = on_state
        try:
            self._serial = _open(port, baud)
        except Exception as exc:  # pyserial raises SerialException or OSError
            raise _explain(port, exc) from None
        self.state = "connected"
        self.reconnects = 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"serial-{port}", daemon=True)

    def start(self) -> "SerialLink":
        self._thread.start()
        return self

    def _set_state(self, state: str) -> None:
        if state != self.state:
            self.state = state
            if self._on_state is not None:
                self._on_state(state)

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._serial is None:
                try:
                    self._serial = _open(self.port, self.baud)
                    self.reconnects += 1
                    self._set_state("connected")
                except Exception:
                    time.sleep(0.2)
                    continue
            try:
                data = self._serial.read(4096)
            except Exception:  # the port went away
                with self._lock:
                    try:
                        self._serial.close()
                    except Exception:
                        pass
                    self._serial = None
                self._set_state("disconnected")
                continue
            if data:
                self._on_bytes(data, time.time())

    def send(self, data: bytes) -> bool:
        with self._lock:
            if self._serial is None:
                return False
            try:
                self._serial.write(data)
                return True
            except Exception:
                return False

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        with self._lock:
            if self._serial is not None:
                self._serial.close()
                self._serial = None
