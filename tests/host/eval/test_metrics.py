"""BROAD error metric, known answers: a pure heading error, a pure tilt, both, and the masks."""

import numpy as np
import pytest
from synthetic import random_attitudes

from strapdown import quaternion as quat
from strapdown.eval.metrics import error_angles, rmse


def about(axis, deg, n):
    return np.tile(quat.from_axis_angle(axis, np.array(np.radians(deg))), (n, 1))


def test_a_rotation_about_the_vertical_is_all_heading():
    ref = random_attitudes(100, seed=1)
    est = quat.multiply(about([0, 0, 1], 7.0, 100), ref)  # earth-frame error
    total, heading, incl = error_angles(est, ref)
    assert np.degrees(total) == pytest.approx(np.full(100, 7.0))
    assert np.degrees(heading) == pytest.approx(np.full(100, 7.0))
    assert np.degrees(incl) == pytest.approx(np.zeros(100), abs=1e-6)


def test_a_rotation_about_a_horizontal_axis_is_all_inclination():
    ref = random_attitudes(100, seed=2)
    est = quat.multiply(about([1, 1, 0], 4.0, 100), ref)
    total, heading, incl = error_angles(est, ref)
    assert np.degrees(incl) == pytest.approx(np.full(100, 4.0))
    assert np.degrees(heading) == pytest.approx(np.zeros(100), abs=1e-6)


def test_heading_then_tilt_splits_into_both_parts():
    ref = random_attitudes(50, seed=3)
    err = quat.multiply(about([0, 0, 1], 10.0, 50), about([0, 1, 0], 3.0, 50))
    est = quat.multiply(err, ref)
    total, heading, incl = error_angles(est, ref)
    assert np.degrees(heading) == pytest.approx(np.full(50, 10.0), rel=1e-9)
    assert np.degrees(incl) == pytest.approx(np.full(50, 3.0), rel=1e-9)
    assert np.all(np.degrees(total) > 10.0)


def test_sign_of_the_quaternion_does_not_matter():
    ref = random_attitudes(20, seed=4)
    total, _, _ = error_angles(-ref, ref)
    assert np.degrees(total).max() < 1e-6


def test_rmse_uses_movement_samples_with_a_valid_reference_and_counts_missing_estimates():
    ref = random_attitudes(10, seed=5)
    est = quat.multiply(about([0, 0, 1], 2.0, 10), ref)
    est[0] = quat.multiply(about([0, 0, 1], 90.0, 1), ref[:1])[0]  # excluded: not moving
    ref_with_nan = ref.copy()
    ref_with_nan[1] = np.nan  # excluded: no reference
    movement = np.ones(10, dtype=bool)
    movement[0] = False
    e = rmse(est, ref_with_nan, movement)
    assert e.total_deg == pytest.approx(2.0)
    assert e.heading_deg == pytest.approx(2.0)
    assert e.inclination_deg == pytest.approx(0.0, abs=1e-6)

    est[5] = np.nan  # a missing estimate counts as 180°
    e = rmse(est, ref, np.ones(10, dtype=bool))
    expected = np.sqrt((90.0**2 + 180.0**2 + 8 * 2.0**2) / 10)
    assert e.total_deg == pytest.approx(expected)

    with pytest.raises(ValueError):
        rmse(est, ref, np.zeros(10, dtype=bool))
