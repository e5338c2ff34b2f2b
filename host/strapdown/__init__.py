"""Strapdown host package: the estimator core (bound from C++), evaluation, and the CLI.

Conventions (the same as firmware/core/quaternion.hpp): quaternions are Hamilton, scalar first
(w, x, y, z), and an attitude q_EB rotates body-frame vectors into the East-North-Up earth frame.
Units: rad, rad/s, m/s², µT, s.
"""

__version__ = "0.1.0"
