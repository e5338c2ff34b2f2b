"""`strapdown boards` and `strapdown flash` as far as this machine allows: the environments are
read from platformio.ini and agree with what `pio project config` says of it; the command flash
runs is right for each; every error path gives its one line; the post-flash check talks to the
virtual board's pseudo-terminal. PlatformIO's own build and upload cannot run here (its registry
is unreachable): a stand-in executable ($STRAPDOWN_PIO) plays its successes and failures."""

import json
import os
import stat
import subprocess
import sys

import pytest

from boards import BOARD, wait_until
from strapdown.boards import environments, repository_root
from strapdown.flash import upload_command

REPO = repository_root()


def strapdown(*args, env=None, timeout=90, **kw):
    return subprocess.run([sys.executable, "-m", "strapdown", *args], capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})}, cwd=REPO, **kw)


def one_line_error(run, text):
    """Progress may come first; the error is one line, the last."""
    assert run.returncode == 2, run.stdout + run.stderr
    lines = run.stderr.strip().splitlines()
    errors = [line for line in lines if line.startswith("strapdown: error:")]
    assert len(errors) == 1 and lines[-1] == errors[0] and "Traceback" not in run.stderr, run.stderr
    assert text in errors[0], errors[0]


def fake_pio(tmp_path, output, code):
    script = tmp_path / "pio"
    script.write_text("#!/bin/sh\n" + "".join(f"echo '{line}'\n" for line in output) + f'echo "$@" > "{tmp_path}/args"\n'
                      f"exit {code}\n")
    script.chmod(0o755)
    return str(script)


def test_boards_lists_every_environment_and_the_ports():
    run = strapdown("boards")
    assert run.returncode == 0, run.stderr
    for env in environments():
        assert env.name in run.stdout
    assert {"esp32dev", "esp32-s3", "esp32-c3", "espnow-gateway", "megaatmega2560", "d1_mini"} <= {e.name for e in environments()}
    assert "look like boards" in run.stdout or "no serial port looks like a board" in run.stdout


def test_the_environments_are_what_platformio_reads_and_the_upload_command_names_each(monkeypatch):
    pio = os.path.join(os.path.dirname(sys.executable), "pio")
    if not os.path.exists(pio):
        pytest.skip("PlatformIO is not installed (make setup installs it)")
    out = subprocess.run([pio, "project", "config", "--json-output", "-d", str(REPO)], capture_output=True, text=True,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    sections = {name: dict(options) for name, options in json.loads(out.stdout)}
    ours = environments()
    assert {f"env:{e.name}" for e in ours} == {s for s in sections if s.startswith("env:")}
    for env in ours:
        options = sections[f"env:{env.name}"]
        assert options["board"] == env.board and options["platform"] == env.platform
        assert any(f.startswith("+<main/") for f in " ".join(options["build_src_filter"]).split()), env.name
        monkeypatch.setenv("STRAPDOWN_PIO", pio)  # the PlatformIO that read the environments above
        assert upload_command(env, "/dev/ttyUSB0") == [pio, "run", "--environment", env.name, "--target", "upload",
                                                       "--upload-port", "/dev/ttyUSB0", "--project-dir", str(REPO)]


def test_flash_errors_are_one_line_each(tmp_path):
    one_line_error(strapdown("flash", "--board", "nope"), "no board environment 'nope'")
    one_line_error(strapdown("flash", "--board", "esp32dev", "--port", "/dev/ttyNOPE"), "no serial port /dev/ttyNOPE")
    one_line_error(strapdown("flash", "--board", "esp32dev"), "no board found on a serial port")
    port = tmp_path / "ttyFAKE"
    port.write_text("")
    pio = fake_pio(tmp_path, ["Tool Manager: Installing espressif/toolchain-xtensa-esp32",
                              "HTTPClientError: Could not resolve host: dl.registry.platformio.org"], 1)
    one_line_error(strapdown("flash", "--board", "esp32dev", "--port", str(port), env={"STRAPDOWN_PIO": pio}),
                   "PlatformIO could not download its toolchain (offline?)")
    pio = fake_pio(tmp_path, ["Uploading .pio/build/esp32dev/firmware.bin", "esptool.py v4.5",
                              "A fatal error occurred: Failed to connect to ESP32: No serial data received."], 1)
    run = strapdown("flash", "--board", "esp32dev", "--port", str(port), env={"STRAPDOWN_PIO": pio})
    one_line_error(run, "upload failed")
    assert "Failed to connect to ESP32" in run.stderr.splitlines()[-1]


def test_a_port_without_permission_gets_the_dialout_hint(tmp_path, monkeypatch):
    """Root opens any port, so the refusal an ordinary user meets is played by os.access."""
    from strapdown import flash
    from strapdown.errors import StrapdownError

    port = tmp_path / "ttyUSB7"
    port.write_text("")
    monkeypatch.setattr(flash.os, "access", lambda path, mode: False)
    with pytest.raises(StrapdownError) as refused:
        flash.flash("esp32dev", str(port), lambda text: None, skip_upload=True)
    assert f"no permission to open {port}" in str(refused.value) and "dialout" in str(refused.value)


def test_flash_uploads_then_waits_for_the_heartbeat_and_names_what_runs(tmp_path):
    tty = tmp_path / "board"
    board = subprocess.Popen([str(BOARD), "--pty-link", str(tty), "--duration", "30"], stderr=subprocess.DEVNULL)
    try:
        assert wait_until(tty.exists, 10)
        pio = fake_pio(tmp_path, ["Building .pio/build/esp32dev/firmware.bin", "Uploading...", "Hard resetting via RTS pin..."], 0)
        run = strapdown("flash", "--board", "esp32dev", "--port", str(tty), env={"STRAPDOWN_PIO": pio})
        assert run.returncode == 0, run.stderr
        args = (tmp_path / "args").read_text().split()
        assert args[:6] == ["run", "--environment", "esp32dev", "--target", "upload", "--upload-port"]
        assert "Hard resetting via RTS pin" in run.stderr  # PlatformIO's progress, streamed
        assert "running: strapdown 0.1.0 virtual board, IMU simulated IMU" in run.stderr
    finally:
        board.terminate()
        board.wait(timeout=5)
    # A port where nothing answers (a pseudo-terminal nobody drives): said so, after the timeout.
    leader, follower = os.openpty()
    try:
        one_line_error(strapdown("flash", "--board", "esp32dev", "--port", os.ttyname(follower), "--check-only",
                                 "--timeout", "1"), "no device on serial")
    finally:
        os.close(leader)
        os.close(follower)


@pytest.mark.parametrize("env", ["uno", "nanoatmega328"])
def test_after_flashing_an_uno_or_nano_it_says_what_to_wire_run_and_what_is_left_out(tmp_path, env):
    """The post-flash message (platformio.ini's custom_after_flash, README "Arduino AVR"), printed
    once the board answers, with the port it was flashed on in the commands."""
    tty = tmp_path / "board"
    board = subprocess.Popen([str(BOARD), "--pty-link", str(tty), "--duration", "30"], stderr=subprocess.DEVNULL)
    try:
        assert wait_until(tty.exists, 10)
        run = strapdown("flash", "--board", env, "--port", str(tty), "--check-only")
    finally:
        board.terminate()
        board.wait(timeout=5)
    assert run.returncode == 0, run.stderr
    lines = run.stderr.splitlines()
    after = lines[next(i for i, line in enumerate(lines) if line.startswith("running: ")) + 1:]
    text = "\n".join(after)
    assert "SDA to A4, SCL to A5" in text and "AD0 to GND" in text and "0x68" in text
    assert "VCC to 5V" in text and "3.3V" in text
    assert f"strapdown gui --serial {tty}:1000000" in text
    assert "leaves out" in text and "signing" in text and "AQUA-KF" in text
    assert "{port}" not in text and "{include:" not in text
    for item in left_out_items():
        assert item in text


def left_out_items():
    """What the Uno/Nano build leaves out, as the firmware's list has it (one item a line)."""
    lines = (REPO / "firmware/app/extras/minimal/left_out.txt").read_text(encoding="utf-8").splitlines()
    return [line.strip() for line in lines if line.strip() and not line.startswith("#")]


def test_what_the_uno_leaves_out_is_written_once_and_named_in_the_readme():
    """The firmware's list (firmware/app/extras/minimal/left_out.txt) is what `strapdown flash` prints
    for both ATmega328P boards (platformio.ini includes it), and the README's Arduino section names
    each item (its words before " (")."""
    items = left_out_items()
    assert len(items) >= 7 and any(i.startswith("AQUA-KF") for i in items) and any("TIMESYNC" in i for i in items)
    after = {e.name: e.after_flash for e in environments()}
    for env in ("uno", "nanoatmega328"):
        assert "; ".join(items) in after[env]
    assert "left_out.txt" not in after["megaatmega2560"] and "leaves out" not in after["megaatmega2560"]
    readme = (REPO / "README.md").read_text(encoding="utf-8")
    arduino = readme[readme.index("## Arduino AVR"):]
    arduino = arduino[:arduino.index("\n## ", 1)]
    for item in items:
        assert item.split(" (")[0] in arduino, item
