"""The estimator benchmark programs that `make bench-avr` times (firmware/main/arduino_avr_bench.cpp),
each on its chip in simavr: they measure a working filter, 6D and 9D, moving and at rest. Their
last attitude is the tumble's own (the samples are consistent with it; then still), the line names
its chip, estimator and mode, the rest is detected and its updates timed, and the simulator's cycle
count between the marker pin's edges agrees with the program's Timer1. The cycle figures
themselves are the benchmark's (bench_avr.py), not asserted here."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "support"))
sys.path.insert(0, str(Path(__file__).resolve().parent))  # bench_avr.py, the benchmark these programs are for

from avr_sim import build  # noqa: E402
from bench_avr import bench_program, estimator_bench  # noqa: E402

VARIANTS = [(mcu, estimator, mode) for mcu in ("atmega2560", "atmega328p") for estimator in ("aqua-kf", "mekf")
            for mode in ("6d", "9d")]


def tumble_truth(t):
    """The benchmark's attitude at time t (its comment: R = Rz(ψ) Ry(θ) Rx(φ)), as a quaternion
    (w, x, y, z) = q_z(ψ) ⊗ q_y(θ) ⊗ q_x(φ)."""
    roll, pitch, yaw = 0.6 * np.sin(1.3 * t), 0.4 * np.sin(0.9 * t + 1.0), 1.2 * np.sin(0.5 * t)

    def about(axis, angle):
        q = np.zeros(4)
        q[0], q[1 + axis] = np.cos(angle / 2), np.sin(angle / 2)
        return q

    def multiply(a, b):
        w1, x1, y1, z1 = a
        w2, x2, y2, z2 = b
        return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                         w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])

    return multiply(multiply(about(2, yaw), about(1, pitch)), about(0, roll))


@pytest.mark.parametrize("mcu,estimator,mode", VARIANTS)
def test_bench_program_tracks_the_tumble(mcu, estimator, mode):
    build(f"build/avr/{mcu}/{bench_program(estimator, mode)}", mcu)
    line, info = estimator_bench(mcu, estimator, mode)  # as make bench-avr runs and reads it
    assert (line["mcu"], line["estimator"], line["mode"], line["updates"]) == (mcu, estimator, mode, 40)
    q = np.array(line["q_e6"]) * 1e-6
    assert abs(line["tumble_end_us"] - 44 * 20000) < 44 * 100  # 44 steps of 20 ms ± 100 µs
    truth = tumble_truth(line["tumble_end_us"] * 1e-6)  # the last of the tumble's 45 updates, then still
    error = np.degrees(2 * np.arccos(min(1.0, abs(q @ truth) / np.linalg.norm(q))))
    print(f"{mcu} {estimator} {mode}: {line['cycles_per_update']} cycles per update (max {line['cycles_max']}); "
          f"at rest {line['cycles_at_rest']} (max {line['cycles_at_rest_max']}, {line['rest_updates']} updates); "
          f"last attitude {error:.2f}° from the tumble's")
    assert error < 0.5
    # the 5 s still: rest detected (after the detector's settling and its 1.5 s), and those updates timed
    assert 50 <= line["rest_updates"] <= 250 and line["cycles_at_rest"] <= line["cycles_at_rest_max"]
    # Timer1 and simavr's own count agree (the marker frames the update: a few instructions more)
    assert info["marker_count"] == 40
    assert abs(info["marker_mean_cycles"] - line["cycles_per_update"]) < 0.01 * line["cycles_per_update"]
    assert line["cycles_min"] <= line["cycles_per_update"] <= line["cycles_max"]
