"""Synthetic sensor data for a known attitude history (test helper)."""

import numpy as np

from strapdown import quaternion as quat

GRAVITY = 9.80665
FIELD_ENU = np.array([0.0, 20.0, -45.0])  # µT: north and down, dip ≈ 66°


def euler_zyx(roll, pitch, yaw):
    qx = quat.from_axis_angle([1.0, 0.0, 0.0], np.asarray(roll, dtype=float))
    qy = quat.from_axis_angle([0.0, 1.0, 0.0], np.asarray(pitch, dtype=float))
    qz = quat.from_axis_angle([0.0, 0.0, 1.0], np.asarray(yaw, dtype=float))
    return quat.multiply(qz, quat.multiply(qy, qx))


def random_attitudes(n, seed=0):
    return quat.normalized(np.random.default_rng(seed).normal(size=(n, 4)))


def body_readings(q):
    """What a still sensor with attitude q_EB (N×4) reads: specific force and field, body frame."""
    q = np.atleast_2d(q)
    inv = quat.conjugate(q)
    acc = quat.rotate(inv, np.tile([0.0, 0.0, GRAVITY], (len(q), 1)))
    mag = quat.rotate(inv, np.tile(FIELD_ENU, (len(q), 1)))
    return acc, mag


def rotating_motion(n, dt, seed=0, noise=True):
    """A smooth tumbling motion: (truth N×4, gyr, acc, mag), optional sensor noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * dt
    omega = np.stack([1.5 * np.sin(0.7 * t), 1.0 * np.cos(0.4 * t), 0.8 * np.sin(0.3 * t + 1.0)], axis=1)
    truth = np.empty((n, 4))
    truth[0] = euler_zyx(0.2, -0.1, 0.5)
    for i in range(1, n):
        rate = np.linalg.norm(omega[i])
        step = quat.from_axis_angle(omega[i] if rate > 0 else [1.0, 0, 0], np.array(rate * dt))
        truth[i] = quat.multiply(truth[i - 1], step)
    acc, mag = body_readings(truth)
    gyr = omega.copy()
    if noise:
        gyr += rng.normal(0, 0.003, gyr.shape)
        acc += rng.normal(0, 0.05, acc.shape)
        mag += rng.normal(0, 0.5, mag.shape)
    return truth, gyr, acc, mag
