"""`strapdown signing setup` against a device that refuses (a board built without signing, the
Uno's "signing: not in this build"): one line naming the device's answer and a non-zero exit,
never exit 0; a confirmation exits 0."""

from types import SimpleNamespace

import pytest
from cli_runs import run_in_process

from strapdown.cli import parameters
from strapdown.protocol import dialect


class AnsweringDevice:
    """Stands in for the DeviceClient on the far side of the serial link: answers SETUP_SIGNING
    with one STATUSTEXT, as the firmware does (device_application.cpp, handleSetupSigning)."""

    def __init__(self, severity, text):
        self.answer = SimpleNamespace(get_type=lambda: "STATUSTEXT", severity=severity, text=text)
        self.setups = []

    def wait_for_device(self, timeout):
        return 1

    def setup_signing(self, system, key, timestamp):
        self.setups.append((system, key))

    def wait_for(self, accept, timeout):
        return self.answer if accept(self.answer) else None

    def close(self):
        pass


@pytest.mark.parametrize("severity, text, refused", [
    ("MAV_SEVERITY_WARNING", "signing: not in this build (USB serial only)", True),
    ("MAV_SEVERITY_WARNING", "signing key refused: only over USB serial", True),
    ("MAV_SEVERITY_INFO", "signing on, key NOT saved: no storage", True),
    ("MAV_SEVERITY_INFO", "signing on, key saved", False),
])
def test_signing_setup_exits_non_zero_when_the_device_refuses(monkeypatch, tmp_path, severity, text, refused):
    device = AnsweringDevice(getattr(dialect(), severity), text)
    monkeypatch.setattr(parameters, "open_client", lambda args, signed: device)
    key = tmp_path / "key"
    code, out, err = run_in_process(["signing", "setup", "--serial", "/dev/null", "--key-file", str(key), "--generate"])
    assert len(device.setups) == 1 and len(device.setups[0][1]) == 32
    if refused:
        assert code != 0 and out == ""
        assert err.strip().splitlines() == [f"strapdown: error: the device says: {text}"]
    else:
        assert code == 0 and out.strip() == f"device: {text}" and err == ""
