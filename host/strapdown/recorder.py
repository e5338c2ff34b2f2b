"""Recording a live link to a tlog: every decoded frame, with the host time it arrived."""

from __future__ import annotations

import threading
import time
from typing import Optional

from .protocol.session import Session
from .protocol.tlog import TlogWriter


class Recorder:
    """Feeds a link's bytes through a Session and writes each good frame to a tlog."""

    def __init__(self, path, session: Optional[Session] = None):
        self.session = session or Session()
        self.writer = TlogWriter(path)
        self._lock = threading.Lock()
        self.started = time.monotonic()

    def on_bytes(self, data: bytes, host_time: float) -> None:
        with self._lock:  # links may call from their own threads
            for msg in self.session.feed(data):
                self.writer.write(msg.get_msgbuf(), int(host_time * 1e6))

    def close(self) -> None:
        self.writer.close()
