"""BROAD trials: loading, running an estimator over them, and the benchmark's figures.

Data: Laidig, Caruso, Cereatti & Seel, "BROAD — A Benchmark for Robust Inertial Orientation
Estimation", Data 6(7):72, 2021, doi:10.3390/data6070072, CC-BY-4.0.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Iterable, List, Optional

import numpy as np

from ..errors import StrapdownError
from ..estimators import Estimator
from .metrics import rmse

REQUIRED = {"imu_gyr": 3, "imu_acc": 3, "imu_mag": 3, "opt_quat": 4}


@dataclass
class BroadTrial:
    name: str
    gyr: np.ndarray  # N×3 rad/s
    acc: np.ndarray  # N×3 m/s²
    mag: np.ndarray  # N×3 µT
    quat_ref: np.ndarray  # N×4 (w x y z), NaN where the markers were lost
    movement: np.ndarray  # N bool
    rate: float  # Hz
    groups: List[str] = field(default_factory=list)


def default_broad_dir() -> Optional[Path]:
    """STRAPDOWN_BROAD_DIR, else ../shared/data/broad beside the repository, else None."""
    env = os.environ.get("STRAPDOWN_BROAD_DIR")
    if env:
        return Path(env) if Path(env).is_dir() else None
    repo = Path(__file__).resolve().parents[3]
    candidate = repo.parent / "shared" / "data" / "broad"
    return candidate if candidate.is_dir() else None


def find_trials(paths: Iterable[str]) -> List[Path]:
    """Expands directories into their .mat files (sorted); keeps files as given."""
    found: List[Path] = []
    for text in paths:
        p = Path(text)
        if p.is_dir():
            mats = sorted(p.glob("*.mat"))
            if not mats:
                raise StrapdownError(f"no .mat trials in {p}", "download BROAD from github.com/dlaidig/broad")
            found.extend(mats)
        elif p.exists():
            found.append(p)
        else:
            raise StrapdownError(f"BROAD trial not found: {p}", "give a directory of .mat files or a .mat file")
    return found


def _groups_for(path: Path) -> List[str]:
    index = path.parent / "trials.json"
    if not index.is_file():
        return []
    try:
        trials = json.loads(index.read_text()).get("trials", {})
    except (OSError, ValueError, AttributeError):
        return []
    entry = trials.get(path.stem, {}) if isinstance(trials, dict) else {}
    groups = entry.get("groups", []) if isinstance(entry, dict) else []
    return [str(g) for g in groups]


def load_trial(path: Path) -> BroadTrial:
    """Reads one BROAD .mat trial, checking every field; errors name the file and the field."""
    import scipy.io

    path = Path(path)
    try:
        data = scipy.io.loadmat(str(path), squeeze_me=True)
    except FileNotFoundError:
        raise StrapdownError(f"BROAD trial not found: {path}") from None
    except Exception as exc:  # scipy raises several types for a file that is not MATLAB v5
        raise StrapdownError(
            f"cannot read {path}: not a MATLAB .mat file ({type(exc).__name__}: {exc})",
            "BROAD trials are MATLAB v5 files from github.com/dlaidig/broad",
        ) from None

    arrays: Dict[str, np.ndarray] = {}
    for key, cols in REQUIRED.items():
        if key not in data:
            raise StrapdownError(f"{path}: missing variable '{key}'", "is this a BROAD trial?")
        try:
            a = np.ascontiguousarray(np.asarray(data[key], dtype=float))
        except (TypeError, ValueError):
            raise StrapdownError(f"{path}: variable '{key}' is not numeric") from None
        if a.ndim != 2 or a.shape[1] != cols:
            raise StrapdownError(f"{path}: '{key}' has shape {a.shape}, expected N×{cols}")
        arrays[key] = a
    n = arrays["imu_gyr"].shape[0]
    for key, a in arrays.items():
        if a.shape[0] != n:
            raise StrapdownError(f"{path}: '{key}' has {a.shape[0]} rows, imu_gyr has {n}")
    if n < 2:
        raise StrapdownError(f"{path}: only {n} samples")
    try:
        rate = float(np.asarray(data.get("sampling_rate")).item())
    except (TypeError, ValueError):
        raise StrapdownError(f"{path}: missing or non-scalar 'sampling_rate'") from None
    if not np.isfinite(rate) or rate <= 0:
        raise StrapdownError(f"{path}: sampling_rate {rate} is not a positive number")
    movement = data.get("movement")
    if movement is None:
        raise StrapdownError(f"{path}: missing variable 'movement'", "is this a BROAD trial?")
    movement = np.asarray(movement).astype(bool).reshape(-1)
    if movement.shape[0] != n:
        raise StrapdownError(f"{path}: 'movement' has {movement.shape[0]} entries, expected {n}")

    return BroadTrial(
        name=path.stem,
        gyr=arrays["imu_gyr"],
        acc=arrays["imu_acc"],
        mag=arrays["imu_mag"],
        quat_ref=arrays["opt_quat"],
        movement=movement,
        rate=rate,
        groups=_groups_for(path),
    )


def evaluate(trials: List[BroadTrial], estimator: Estimator, params: Dict[str, object]) -> dict:
    """Runs `estimator` over every trial; returns the JSON-ready result of `strapdown eval broad`."""
    rows = []
    samples = 0
    seconds = 0.0
    for trial in trials:
        out = estimator.run(trial.gyr, trial.acc, trial.mag, trial.rate, params)
        try:
            e = rmse(out.quaternions, trial.quat_ref, trial.movement)
        except ValueError as exc:
            raise StrapdownError(f"{trial.name}: {exc}") from None
        rows.append(
            {
                "name": trial.name,
                "total_rmse_deg": e.total_deg,
                "heading_rmse_deg": e.heading_deg,
                "inclination_rmse_deg": e.inclination_deg,
            }
        )
        samples += trial.gyr.shape[0]
        seconds += out.seconds

    def mean_of(selected):
        return {
            k: float(np.mean([r[k] for r in selected]))
            for k in ("total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg")
        }

    result = {
        "estimator": estimator.name,
        "params": params,
        "trials": rows,
        "mean": mean_of(rows),
        "updates_per_s": samples / seconds if seconds > 0 else float("inf"),
    }
    groups = {}
    for group in ("undisturbed", "disturbed"):
        selected = [r for r, t in zip(rows, trials) if group in t.groups]
        if selected:
            groups[group] = dict(mean_of(selected), trials=len(selected))
    if groups:
        result["groups"] = groups
    return result
