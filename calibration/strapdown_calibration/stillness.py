"""Finding the still parts of a recording: windows whose spread is at the sensor's noise floor."""

from __future__ import annotations

from typing import List, Tuple

import numpy as np


def window_std(x: np.ndarray, window: int) -> np.ndarray:
    """Per-window (non-overlapping) standard deviation of each column, shape (windows, columns)."""
    n = (len(x) // window) * window
    if n == 0:
        return np.empty((0, x.shape[1]))
    return x[:n].reshape(-1, window, x.shape[1]).std(axis=1)


def still_runs(x: np.ndarray, window: int, factor: float = 2.0, relative_floor: float = 0.0) -> List[Tuple[int, int]]:
    """Contiguous still stretches as (start, end) sample indices. A window is still when every
    column's spread is within `factor` × the recording's quietest windows (its noise floor), or
    within `relative_floor` × the signal's norm, whichever is larger."""
    spread = window_std(x, window)
    if len(spread) == 0:
        return []
    floor = np.percentile(spread, 5, axis=0)
    norm = np.median(np.linalg.norm(x, axis=1))
    limit = np.maximum(factor * floor, relative_floor * norm)
    still = np.all(spread <= limit + 1e-12, axis=1)
    runs, start = [], None
    for i, s in enumerate(still):
        if s and start is None:
            start = i
        if not s and start is not None:
            runs.append((start * window, i * window))
            start = None
    if start is not None:
        runs.append((start * window, len(still) * window))
    return runs
