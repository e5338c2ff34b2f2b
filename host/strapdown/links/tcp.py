"""TCP link to a board's (or the virtual board's) TCP server, reconnecting when it drops."""

from __future__ import annotations

import socket
import threading
import time
from typing import Callable, Optional, Tuple

from ..errors import StrapdownError


def parse_tcp_address(text: str) -> Tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise StrapdownError(f"--tcp {text!r} is not HOST:PORT", "e.g. --tcp 192.168.4.1:5760")
    return host, int(port)


class TcpLink:
    def __init__(self, host: str, port: int, on_bytes: Callable[[bytes, float], None],
                 on_state: Optional[Callable[[str], None]] = None):
        self.address = (host, port)
        self._on_bytes, self._on_state = on_bytes, on_state
        try:
            self._sock = socket.create_connection(self.address, timeout=3)
        except OSError as exc:
            raise StrapdownError(f"cannot connect to TCP {host}:{port}: {exc.strerror or exc}",
                                 "is the board on this network and its TCP server enabled?") from None
        self._sock.settimeout(0.2)
        self.state, self.reconnects = "connected", 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"tcp-{port}", daemon=True)

    def start(self) -> "TcpLink":
        self._thread.start()
        return self

    def _set_state(self, state: str) -> None:
        if state != self.state:
            self.state = state
            if self._on_state is not None:
                self._on_state(state)

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._sock is None:
                try:
                    sock = socket.create_connection(self.address, timeout=1)
                    sock.settimeout(0.2)
                    with self._lock:
                        self._sock = sock
                    self.reconnects += 1
                    self._set_state("connected")
                except OSError:
                    time.sleep(0.2)
                    continue
            try:
                data = self._sock.recv(65536)
                if not data:
                    raise ConnectionResetError
            except socket.timeout:
                continue
            except OSError:
                with self._lock:
                    self._sock.close()
                    self._sock = None
                self._set_state("disconnected")
                continue
            self._on_bytes(data, time.time())

    def send(self, data: bytes) -> bool:
        with self._lock:
            if self._sock is None:
                return False
            try:
                self._sock.sendall(data)
                return True
            except OSError:
                return False

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        with self._lock:
            if self._sock is not None:
                self._sock.close()
                self._sock = None
