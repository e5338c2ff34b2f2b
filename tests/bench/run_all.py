"""Benchmarks of the host-visible figures, one JSON object per line (run by `make bench`).

Every figure says what it is, its value and unit, and the peer it is compared with, all measured in
this one run on this machine:
  * BROAD dev-set accuracy of the MEKF and AQUA-KF (9D and 6D), with VQF real-time beside them,
    at its defaults and at its best real-time tuning (tauAcc 3 s, tauMag 18 s).
    Data: Laidig, Caruso, Cereatti & Seel, Data 6(7):72, 2021 (CC-BY-4.0).
  * Updates per second of our C++ core through its batch call, next to VQF's C++ batch call
    (`vqf` on PyPI) on the same samples; and through the per-sample Python object, next to
    x-io Fusion (`imufusion` on PyPI), which has only a per-sample Python call.
Timings are the best of several repeats, interleaved, so a busy machine slows both sides alike.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "support"))

from strapdown import _core  # noqa: E402
from strapdown.estimators import get_estimator, resolve_parameters  # noqa: E402
from strapdown.eval import broad  # noqa: E402


def emit(**fields):
    print(json.dumps(fields), flush=True)


def best_rate(fn, samples: int, repeats: int = 5) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return samples / best


def accuracy(trials):
    runs = {
        "mekf": ("mekf", {}),
        "mekf-6d": ("mekf", {"mode": "6d"}),
        "aqua-kf": ("aqua-kf", {}),
        "aqua-kf-6d": ("aqua-kf", {"mode": "6d"}),
        "vqf": ("vqf", {}),
        "vqf-tuned": ("vqf", {"tauAcc": "3", "tauMag": "18"}),
        "fusion": ("fusion", {}),
    }
    results = {}
    for label, (name, overrides) in runs.items():
        est = get_estimator(name)
        results[label] = broad.evaluate(trials, est, resolve_parameters(est, overrides))
    peers = (("vqf", "vqf (real-time 9D, defaults)"), ("vqf-tuned", "vqf (real-time 9D, tauAcc=3 tauMag=18)"))
    for label in ("mekf", "mekf-6d", "aqua-kf", "aqua-kf-6d", "fusion"):
        r = results[label]
        for metric in ("total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg"):
            for peer_label, peer_name in peers:
                emit(bench="broad", estimator=label, set="dev", trials=len(trials), metric=metric,
                     what=f"{label} BROAD mean {metric.split('_')[0]} RMSE", value=round(r["mean"][metric], 3),
                     unit="deg", peer=peer_name, peer_value=round(results[peer_label]["mean"][metric], 3))
        for group, g in r.get("groups", {}).items():
            for peer_label, peer_name in peers:
                emit(bench="broad", estimator=label, set=f"dev/{group}", trials=g["trials"], metric="total_rmse_deg",
                     what=f"{label} BROAD {group} mean total RMSE", value=round(g["total_rmse_deg"], 3), unit="deg",
                     peer=peer_name, peer_value=round(results[peer_label]["groups"][group]["total_rmse_deg"], 3))


def emit_ratio(what, value, peer, peer_value, missing):
    if peer_value is None:
        emit(bench="throughput", what=what, value=round(value), unit="updates/s", peer=None, note=missing)
    else:
        emit(bench="throughput", what=what, value=round(value), unit="updates/s", peer=peer,
             peer_value=round(peer_value), ratio=round(value / peer_value, 3))


def throughput(gyr, acc, mag, rate):
    n = len(gyr)
    dt = 1.0 / rate
    try:
        from vqf import VQF
    except ImportError:
        VQF = None
    mekf, aqua_kf, peer = [], [], []
    for _ in range(3):  # interleave so every side sees the same machine load
        mekf.append(best_rate(lambda: _core.run_mekf(gyr, acc, mag, dt), n, repeats=2))
        aqua_kf.append(best_rate(lambda: _core.run_aqua_kf(gyr, acc, mag, dt), n, repeats=2))
        if VQF is not None:
            peer.append(best_rate(lambda: VQF(dt).updateBatch(gyr, acc, mag), n, repeats=2))
    peer_rate = max(peer) if peer else None
    emit_ratio("MEKF 9D updates/s, C++ core via its batch call (float)", max(mekf),
               "vqf VQF.updateBatch 9D (C++)", peer_rate, "vqf not installed")
    emit_ratio("AQUA-KF 9D updates/s, C++ core via its batch call (float)", max(aqua_kf),
               "vqf VQF.updateBatch 9D (C++)", peer_rate, "vqf not installed")
    emit(bench="throughput", what="MEKF update cost relative to AQUA-KF (time per update)",
         value=round(max(aqua_kf) / max(mekf), 3), unit="x", peer="aqua-kf", peer_value=1.0)

    try:
        import imufusion
    except ImportError:
        imufusion = None
    m = min(n, 100000)
    f = _core.MultiplicativeKalmanFilter()

    def ours_per_sample():
        for i in range(m):
            f.update(gyr[i], acc[i], mag[i], dt)

    ours_ps = best_rate(ours_per_sample, m, repeats=3)
    if imufusion is not None:
        ahrs = imufusion.Ahrs()
        ahrs.set_sample_period(dt)
        gyr_deg = np.ascontiguousarray(np.degrees(gyr))
        acc_g = np.ascontiguousarray(acc / 9.81)

        def fusion_per_sample():
            for i in range(m):
                ahrs.update(gyr_deg[i], acc_g[i], mag[i])

        peer_ps = best_rate(fusion_per_sample, m, repeats=3)
    else:
        peer_ps = None
    emit_ratio("MEKF 9D updates/s, per-sample Python call of the C++ object", ours_ps,
               "imufusion Ahrs.update (C, per-sample Python call)", peer_ps, "imufusion not installed")


def main():
    directory = broad.default_broad_dir()
    if directory is not None:
        trials = [broad.load_trial(p) for p in broad.find_trials([str(directory)])]
        accuracy(trials)
        gyr = np.ascontiguousarray(np.concatenate([t.gyr for t in trials]))
        acc = np.ascontiguousarray(np.concatenate([t.acc for t in trials]))
        mag = np.ascontiguousarray(np.concatenate([t.mag for t in trials]))
        throughput(gyr, acc, mag, trials[0].rate)
    else:
        emit(bench="broad", what="BROAD accuracy", value=None, unit="deg", peer=None,
             skipped="BROAD data not found: set STRAPDOWN_BROAD_DIR or put it in ../shared/data/broad")
        from synthetic import rotating_motion

        _, gyr, acc, mag = rotating_motion(200000, 1 / 285.7, seed=0)
        throughput(gyr, acc, mag, 285.7)


if __name__ == "__main__":
    main()
