"""`strapdown flash`: build and upload a board's firmware through PlatformIO, then prove the new
firmware runs: its HEARTBEAT on the port, and its version, board and IMU (AUTOPILOT_VERSION and
the STATUSTEXT that comes with it)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections import deque
from typing import Callable, List, Optional

from . import children
from .boards import Environment, board_ports, environment, repository_root
from .errors import StrapdownError
from .protocol import dialect

OFFLINE_SIGNS = ("HTTPClientError", "Could not resolve", "Name or service not known", "Temporary failure in name resolution",
                 "Max retries exceeded", "ConnectionError", "Network is unreachable", "getaddrinfo failed",
                 "Failed to establish a new connection")
UPLOAD_SIGNS = ("Failed to connect", "A fatal error occurred", "avrdude:", "Upload failed", "Timed out waiting for packet",
                "could not open port", "No serial data received", "not in sync")


def platformio_command() -> List[str]:
    """How to run PlatformIO: $STRAPDOWN_PIO (a path), `pio` on the PATH, or this Python's module."""
    override = os.environ.get("STRAPDOWN_PIO")
    if override:
        return [override]
    found = shutil.which("pio") or shutil.which("platformio")
    if found:
        return [found]
    try:
        import platformio  # noqa: F401
    except ImportError:
        raise StrapdownError("PlatformIO is not installed", "pip install platformio (or `make setup`)") from None
    return [sys.executable, "-m", "platformio"]


def upload_command(env: Environment, port: str) -> List[str]:
    root = repository_root()
    return [*platformio_command(), "run", "--environment", env.name, "--target", "upload", "--upload-port", port,
            "--project-dir", str(root)]


def choose_port(port: Optional[str]) -> str:
    if port:
        if not os.path.exists(port):
            raise StrapdownError(f"no serial port {port}", "is the board plugged in? `strapdown boards` lists the ports")
        return port
    ports = board_ports()
    if not ports:
        raise StrapdownError("no board found on a serial port", "plug it in (a data cable, not a charging one), "
                             "or give --port; `strapdown boards` lists what is there")
    if len(ports) > 1:
        listed = ", ".join(f"{p.device} ({p.chip})" for p in ports)
        raise StrapdownError(f"several boards found: {listed}", "say which with --port")
    return ports[0].device


def check_permission(port: str) -> None:
    if not os.access(port, os.R_OK | os.W_OK):
        raise StrapdownError(f"no permission to open {port}",
                             "add yourself to the dialout group: sudo usermod -aG dialout $USER, then log in again")


def run_platformio(command: List[str], echo: Callable[[str], None]) -> None:
    """Runs PlatformIO, echoing its output; on failure, one line saying what failed and why."""
    tail: deque = deque(maxlen=8)
    offline = upload = False
    try:
        with children.running(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                              bufsize=1) as process:
            assert process.stdout is not None
            for line in process.stdout:
                line = line.rstrip("\n")
                echo(line)
                tail.append(line)
                offline = offline or any(sign in line for sign in OFFLINE_SIGNS)
                upload = upload or any(sign in line for sign in UPLOAD_SIGNS)
            status = process.wait()
    except StrapdownError as exc:  # it could not start
        raise StrapdownError(f"PlatformIO: {exc.message}", "pip install platformio") from None
    if status == 0:
        return
    last = " | ".join(l.strip() for l in tail if l.strip())[-400:]
    if offline:
        raise StrapdownError("PlatformIO could not download its toolchain (offline?)",
                             "connect to the internet once; PlatformIO keeps the toolchain afterwards")
    if upload:
        raise StrapdownError(f"upload failed: {last}", "check the port and the cable; some boards need BOOT held "
                             "while the upload starts")
    raise StrapdownError(f"the firmware did not build: {last}")


def confirm_running(port: str, baud: int, timeout: float, say: Callable[[str], None]) -> str:
    """Waits for the board's HEARTBEAT on `port` and returns what it says of itself."""
    from .connection import link_factory
    from .device_client import DeviceClient

    client = DeviceClient(link_factory("serial", f"{port}:{baud}")[0], f"serial {port}")
    try:
        system = client.wait_for_device(timeout)
        texts: List[str] = []

        def version_text(m):
            if m.get_type() == "STATUSTEXT" and m.text.startswith("strapdown "):
                texts.append(m.text)
                return True
            return False

        mavlink = dialect()
        client.send(client.mav.command_long_encode(system, 0, mavlink.MAV_CMD_REQUEST_MESSAGE, 0,
                                                    mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION, 0, 0, 0, 0, 0, 0))
        client.wait_for(version_text, 3.0)
        about = texts[0] if texts else "strapdown firmware (it did not say its version)"
        say(f"running: {about} (system {system})")
        return about
    finally:
        client.close()


def flash(board: str, port: Optional[str], say: Callable[[str], None], timeout: float = 15.0,
          skip_upload: bool = False) -> str:
    env = environment(board)
    port = choose_port(port)
    check_permission(port)
    if not skip_upload:
        command = upload_command(env, port)
        say(f"building and uploading {env.name} ({env.board}) to {port}: {' '.join(command)}")
        run_platformio(command, lambda line: say(f"  {line}"))
    say(f"waiting for the board on {port}…")
    about = confirm_running(port, env.monitor_speed or 921600, timeout, say)
    for line in env.after_flash.splitlines():
        if line.strip():
            say(line.strip().replace("{port}", port))
    return about
