"""`strapdown calibrate fit` as a user runs it: CSV with named columns or a tlog, JSON record,
exit status 0 only when accepted, one-line errors."""

import json
import subprocess
import sys

import numpy as np
from synthetic import random_attitudes

from strapdown import quaternion as quat

FIELD = np.array([0.0, 20.0, -45.0])


def cli(*args):
    return subprocess.run([sys.executable, "-m", "strapdown", "calibrate", "fit", *args], capture_output=True,
                          text=True, timeout=120)


def write_csv(path, t, **columns):
    names = ["t"] + [n for key in columns for n in {"mag": ["mx", "my", "mz"], "gyr": ["gx", "gy", "gz"]}[key]]
    data = np.column_stack([t] + list(columns.values()))
    path.write_text(",".join(names) + "\n" + "\n".join(",".join(f"{v:.6f}" for v in row) for row in data) + "\n")
    return path


def test_json_record_has_the_documented_shape(tmp_path):
    q = random_attitudes(2000, seed=7)
    m = quat.rotate(quat.conjugate(q), np.tile(FIELD, (2000, 1))) + np.array([20.0, -10.0, 5.0])
    out = cli("--sensor", "mag", str(write_csv(tmp_path / "mag.csv", np.arange(2000) * 0.01, mag=m)), "--json",
              "--field-ut", "49.24")
    assert out.returncode == 0, out.stderr
    record = json.loads(out.stdout)
    assert record["sensor"] == "mag" and record["accepted"] is True and record["reasons"] == []
    assert np.allclose(record["params"]["bias"], [20.0, -10.0, 5.0], atol=0.3)
    assert np.asarray(record["params"]["soft_iron_inv"]).shape == (3, 3)
    assert {"norm_std_relative", "coverage", "condition"} <= set(record["quality"])


def test_refusals_exit_non_zero_with_the_reason(tmp_path):
    yaw = np.linspace(0, 4 * np.pi, 1000)
    q = quat.from_axis_angle(np.tile([0.0, 0.0, 1.0], (1000, 1)), yaw)
    flat = quat.rotate(quat.conjugate(q), np.tile(FIELD, (1000, 1)))
    out = cli("--sensor", "mag", str(write_csv(tmp_path / "flat.csv", np.arange(1000) * 0.01, mag=flat)), "--json")
    assert out.returncode == 2
    assert json.loads(out.stdout)["accepted"] is False
    assert "nearly in a plane" in out.stderr and "Traceback" not in out.stderr
    rng = np.random.default_rng(2)
    moving = np.column_stack([np.sin(np.arange(300) * 0.3 + k) for k in range(3)]) * 50 + rng.normal(0, 2, (300, 3))
    out = cli("--sensor", "gyro", str(write_csv(tmp_path / "gyr.csv", np.arange(300) * 0.01, gyr=moving)))
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "never kept still" in out.stderr or "the sensor moved" in out.stderr


def test_input_errors_are_one_line(tmp_path):
    out = cli("--sensor", "mag", str(tmp_path / "none.csv"))
    assert out.returncode == 2 and out.stderr.strip() == f"strapdown: error: file not found: {tmp_path / 'none.csv'}"
    (tmp_path / "bad.csv").write_text("t,mx,my,mz\n0,1,two,3\n")
    out = cli("--sensor", "mag", str(tmp_path / "bad.csv"))
    assert out.returncode == 2 and "is not a number" in out.stderr
    (tmp_path / "nomag.csv").write_text("t,gx,gy,gz\n0,1,2,3\n")
    out = cli("--sensor", "mag", str(tmp_path / "nomag.csv"))
    assert out.returncode == 2 and "no mag columns" in out.stderr and "mx my mz" in out.stderr
