"""Our AQUA against a peer implementation: the `ahrs` package's algebraic AQUA (AQUA.estimate).

Conventions differ, and the test states how: `ahrs` returns Valenti's quaternion, which rotates
the earth frame into the body frame (the conjugate of our q_EB), and its earth frame has x toward
magnetic north, y west, z up (NWU), where ours is East-North-Up. NWU → ENU is a quarter turn about
the vertical, so on the same inputs  q_ours = q_z(+90°) ⊗ conj(q_ahrs)  (up to sign).
"""

import numpy as np
import pytest
from synthetic import body_readings, random_attitudes

from strapdown import _core
from strapdown import quaternion as quat

ahrs_aqua = pytest.importorskip("ahrs.filters").AQUA


def test_same_attitudes_as_the_ahrs_package_after_the_documented_frame_change():
    q_true = random_attitudes(200, seed=11)
    acc, mag = body_readings(q_true)
    rng = np.random.default_rng(12)
    acc += rng.normal(0, 0.2, acc.shape)  # noisy inputs: both must do the same with them
    mag += rng.normal(0, 2.0, mag.shape)
    ours, status = _core.aqua(acc, mag)
    assert np.all(status == 0)

    peer = ahrs_aqua()
    theirs = np.array([peer.estimate(acc[i], mag[i]) for i in range(len(acc))])
    nwu_to_enu = quat.from_axis_angle([0.0, 0.0, 1.0], np.array(np.pi / 2))
    converted = quat.multiply(nwu_to_enu, quat.conjugate(theirs))
    dot = np.abs(np.sum(converted * ours, axis=1))
    assert np.degrees(2 * np.arccos(np.clip(dot, 0, 1))).max() < 1e-5
