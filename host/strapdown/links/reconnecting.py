"""The read loop every connected link shares: read on a thread, hand bytes over, and when the
connection breaks, say so and reopen it until it is back (or the link is closed)."""

from __future__ import annotations

import threading
import time
from typing import Callable, Optional


class ReconnectingLink:
    """Subclasses provide _connect() → handle, _read(handle) → bytes (b"" for nothing yet; raise
    OSError when broken), _write(handle, data) and _disconnect(handle)."""

    RETRY_S = 0.2

    def __init__(self, name: str, on_bytes: Callable[[bytes, float], None],
                 on_state: Optional[Callable[[str], None]], handle):
        self._on_bytes, self._on_state = on_bytes, on_state
        self._handle = handle
        self.state, self.reconnects = "connected", 0
        self._lock = threading.Lock()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)

    def start(self):
        self._thread.start()
        return self

    def _set_state(self, state: str) -> None:
        if state != self.state:
            self.state = state
            if self._on_state is not None:
                self._on_state(state)

    def _run(self) -> None:
        while not self._stop.is_set():
            if self._handle is None:
                try:
                    handle = self._connect()
                except Exception:  # not back yet
                    time.sleep(self.RETRY_S)
                    continue
                with self._lock:
                    self._handle = handle
                self.reconnects += 1
                self._set_state("connected")
            try:
                data = self._read(self._handle)
            except Exception:  # the connection broke
                with self._lock:
                    self._close_handle()
                self._set_state("disconnected")
                continue
            if data:
                self._on_bytes(data, time.time())

    def _close_handle(self) -> None:
        if self._handle is not None:
            try:
                self._disconnect(self._handle)
            except Exception:
                pass
            self._handle = None

    def send(self, data: bytes) -> bool:
        with self._lock:
            if self._handle is None:
                return False
            try:
                self._write(self._handle, data)
                return True
            except Exception:
                return False

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=2)
        with self._lock:
            self._close_handle()
