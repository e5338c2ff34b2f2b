"""The MEKF through the binding: same C++ in batch and per sample, and what a user relies on."""

import numpy as np
from synthetic import rotating_motion

from strapdown import _core
from strapdown.eval.metrics import error_angles


def rms_deg(x):
    return float(np.degrees(np.sqrt(np.mean(x * x))))


def test_batch_equals_the_per_sample_object_bit_for_bit():
    truth, gyr, acc, mag = rotating_motion(3000, 0.005, seed=21)
    batch, flags = _core.run_mekf(gyr, acc, mag, 0.005)
    f = _core.MultiplicativeKalmanFilter()
    for i in range(len(gyr)):
        assert f.update(gyr[i], acc[i], mag[i], 0.005) == flags[i]
        assert np.array_equal(f.quaternion, batch[i])
    assert f.covariance.shape == (6, 6)
    assert np.all(np.linalg.eigvalsh(f.covariance) > 0)


def test_an_uncalibrated_magnetometer_still_helps_heading_and_never_tilts():
    """Ten minutes of tumbling with a gyroscope bias and no rest: hard iron left in the field."""
    dt = 0.01
    truth, gyr, acc, mag = rotating_motion(60000, dt, seed=5)
    gyr = gyr + np.array([0.002, -0.003, 0.0035])
    hard_iron = np.array([15.0, -10.0, 12.0])  # µT, against a 49 µT field
    results = {}
    for name, field in (("6d", None), ("calibrated", mag), ("uncalibrated", mag + hard_iron)):
        q, _ = _core.run_mekf(gyr, acc, field, dt)
        _, heading, inclination = error_angles(q, truth)
        results[name] = (rms_deg(heading), rms_deg(inclination))
    assert results["calibrated"][0] < 0.5
    assert results["uncalibrated"][0] < 0.5 * results["6d"][0]
    assert results["uncalibrated"][1] < 0.3  # inclination untouched by the bad field
    assert results["6d"][1] < 0.3


def test_the_bias_estimate_is_exposed_and_learned_at_rest():
    f = _core.MultiplicativeKalmanFilterF64()
    bias = np.array([0.01, -0.004, 0.006])
    rng = np.random.default_rng(3)
    acc = np.array([0.0, 0.0, 9.80665])
    mag = np.array([0.0, 20.0, -45.0])
    for _ in range(1200):
        f.update(bias + rng.normal(0, 0.003, 3), acc + rng.normal(0, 0.05, 3), mag + rng.normal(0, 0.5, 3), 0.005)
    assert f.at_rest
    assert np.abs(f.gyroscope_bias - bias).max() < 5e-4
    assert f.flags & _core.flags.AT_REST
