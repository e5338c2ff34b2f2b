"""TCP link to a board's (or the virtual board's) TCP server, reconnecting when it drops."""

from __future__ import annotations

import socket
from typing import Callable, Optional, Tuple

from ..errors import StrapdownError
from .reconnecting import ReconnectingLink


def parse_tcp_address(text: str) -> Tuple[str, int]:
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 1 <= int(port) <= 65535:
        raise StrapdownError(f"--tcp {text!r} is not HOST:PORT", "e.g. --tcp 192.168.4.1:5760")
    return host, int(port)


class TcpLink(ReconnectingLink):
    def __init__(self, host: str, port: int, on_bytes: Callable[[bytes, float], None],
                 on_state: Optional[Callable[[str], None]] = None):
        self.address = (host, port)
        try:
            handle = self._connect(timeout=3)
        except OSError as exc:
            raise StrapdownError(f"cannot connect to TCP {host}:{port}: {exc.strerror or exc}",
                                 "is the board on this network and its TCP server enabled?") from None
        super().__init__(f"tcp-{port}", on_bytes, on_state, handle)

    def _connect(self, timeout: float = 1.0):
        sock = socket.create_connection(self.address, timeout=timeout)
        sock.settimeout(0.2)
        return sock

    def _read(self, handle) -> bytes:
        try:
            data = handle.recv(65536)
        except socket.timeout:
            return b""
        if not data:
            raise ConnectionResetError("closed by the board")
        return data

    def _write(self, handle, data: bytes) -> None:
        handle.sendall(data)

    def _disconnect(self, handle) -> None:
        handle.close()
