"""Orientation error metrics exactly as the BROAD paper defines them.

Laidig, Caruso, Cereatti & Seel, "BROAD — A Benchmark for Robust Inertial Orientation Estimation",
Data 6(7):72, 2021, section 4: the error quaternion is taken in the earth frame,
q_err = q_est ⊗ q_ref⁻¹ (the optical reference is already expressed in the IMU's magnetic-north
ENU frame, so no alignment is estimated); the total error is its rotation angle; the heading error
is the angle of its rotation about the vertical axis and the inclination error is the angle of
what remains: with q_err = (w, x, y, z),

    total       = 2 arccos |w|
    heading     = 2 arctan(|z| / |w|)
    inclination = 2 arccos √(w² + z²)

RMSE over the samples flagged in `movement`, ignoring samples whose reference is NaN.
"""

from dataclasses import dataclass

import numpy as np

from .. import quaternion as quat


@dataclass
class ErrorRmse:
    total_deg: float
    heading_deg: float
    inclination_deg: float


def error_angles(q_est: np.ndarray, q_ref: np.ndarray):
    """Per-sample (total, heading, inclination) errors in rad. NaN rows of q_est count as 180°."""
    q_err = quat.normalized(quat.multiply(q_est, quat.conjugate(q_ref)))
    w, x, y, z = np.abs(q_err).T
    # The paper's arccos forms, written with atan2 of the same half-angle cosine and sine
    # (|q_err| = 1), which keeps full precision for small errors.
    total = 2.0 * np.arctan2(np.sqrt(x * x + y * y + z * z), w)
    heading = 2.0 * np.arctan2(z, w)
    inclination = 2.0 * np.arctan2(np.sqrt(x * x + y * y), np.sqrt(w * w + z * z))
    lost = ~np.isfinite(q_est).all(axis=1)
    total[lost] = heading[lost] = inclination[lost] = np.pi  # an estimate that is missing is wrong
    return total, heading, inclination


def rmse(q_est: np.ndarray, q_ref: np.ndarray, movement: np.ndarray) -> ErrorRmse:
    """BROAD RMSE (degrees) over movement samples with a valid reference."""
    mask = np.asarray(movement, dtype=bool) & np.isfinite(q_ref).all(axis=1)
    if not mask.any():
        raise ValueError("no movement samples with a valid reference")
    total, heading, inclination = error_angles(q_est[mask], q_ref[mask])

    def r(x):
        return float(np.degrees(np.sqrt(np.mean(x * x))))

    return ErrorRmse(r(total), r(heading), r(inclination))
