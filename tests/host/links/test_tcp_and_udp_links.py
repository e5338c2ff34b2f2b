"""TCP and UDP links against the virtual board: data flows, and the link recovers by itself when
the board goes away and comes back."""

import socket
import subprocess
import time

import pytest

from strapdown.errors import StrapdownError
from strapdown.links.tcp import TcpLink, parse_tcp_address
from strapdown.links.udp import UdpLink
from strapdown.protocol.session import Session
from boards import BOARD, free_port, wait_until


def board(*args):
    return subprocess.Popen([str(BOARD), *args, "--duration", "30"], stderr=subprocess.DEVNULL)


def connect_tcp(port, session, states):
    end = time.monotonic() + 10
    while True:
        try:
            return TcpLink("127.0.0.1", port, lambda d, t: session.feed(d), on_state=states.append).start()
        except StrapdownError:
            if time.monotonic() > end:
                raise
            time.sleep(0.05)


def test_tcp_address_errors():
    assert parse_tcp_address("192.168.4.1:5760") == ("192.168.4.1", 5760)
    with pytest.raises(StrapdownError, match="is not HOST:PORT"):
        parse_tcp_address("5760")


def test_tcp_link_recovers_when_the_board_restarts():
    port = free_port(socket.SOCK_STREAM)
    session, states = Session(), []
    b = board("--tcp", str(port))
    link = connect_tcp(port, session, states)
    try:
        assert wait_until(lambda: session.stats.messages > 50)
        b.terminate()
        b.wait(timeout=10)
        assert wait_until(lambda: link.state == "disconnected")
        before = session.stats.messages
        b = board("--tcp", str(port))
        assert wait_until(lambda: link.state == "connected" and session.stats.messages > before + 50)
        assert states == ["disconnected", "connected"]
    finally:
        link.close()
        b.terminate()
        b.wait(timeout=10)


def test_udp_source_that_falls_silent_and_returns_is_picked_up_again():
    port = free_port(socket.SOCK_DGRAM)
    session = Session()
    link = UdpLink("127.0.0.1", port, lambda d, t: session.feed(d)).start()
    link.SILENT_AFTER_S = 0.5
    assert link.state == "waiting"
    b = board("--udp", f"127.0.0.1:{port}")
    try:
        assert wait_until(lambda: session.stats.messages > 50 and link.state == "connected")
        b.terminate()
        b.wait(timeout=10)
        assert wait_until(lambda: link.state == "silent")
        before = session.stats.messages
        b = board("--udp", f"127.0.0.1:{port}")
        assert wait_until(lambda: link.state == "connected" and session.stats.messages > before + 50)
    finally:
        link.close()
        b.terminate()
        b.wait(timeout=10)
