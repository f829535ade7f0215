#!/usr/bin/env python3
"""Time of one 4-DOF KBVS control update on a 480x640 frame, fast path against a straight one.

    python tests/benchmarks/bench_kbvs.py [--repeat 50] [--spec derivations/kbvs_se2z.yaml]

An update is what the robot loop does per frame after the frame arrives: the kernel
measurements and their Jacobians (image kernels for x-y, the magnitude of the FFT of the
segmented frame for depth and roll, one FFT serving both), and the four gradient fields of the
controller. ``update`` is :meth:`MeasurementModel.measure` (float32, separable factors, only
the FFT columns the kernels reach); ``baseline`` is :meth:`measure_reference`, the same maths
written straight (float64, the full ``numpy.fft.rfft2``, one dense sum per array), measured in
the same run on the same frames. Both give the same numbers (checked below). Rendering the
frame is the simulator's cost, not the controller's, and is not timed.

The table is for people; the LAST line is one JSON object ``{"update_ms", "baseline_ms"}``
(medians). Target: at most 5 ms per update. Not collected by pytest.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

# one BLAS thread: the update's matrix products are small, and a threaded BLAS on a shared
# 2-core machine spends more time waking threads than multiplying (10x slower measured)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from lie_reduce.kbvs.experiment import Servo, read_experiment, start_pose  # noqa: E402
from lie_reduce.spec import load_spec  # noqa: E402

TARGET_MS = 5.0


def _median_ms(update, frames, repeat) -> float:
    times = []
    for i in range(repeat):
        frame = frames[i % len(frames)]
        start = time.perf_counter()
        update(frame)
        times.append(time.perf_counter() - start)
    return 1000 * statistics.median(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=50)
    parser.add_argument("--spec", default=str(ROOT / "derivations" / "kbvs_se2z.yaml"))
    args = parser.parse_args(argv)
    spec = load_spec(args.spec)
    experiment = read_experiment(spec.blocks["kbvs"], spec.parameters)
    rows, result = [], {}
    for kernel_set in ("default", "thesis"):
        servo = Servo(experiment, kernel_set)
        rng = np.random.default_rng(0)
        frames = [servo.frame(start_pose(experiment, rng), rng) for _ in range(5)]
        model, controller = servo.model, servo.controller

        def fast(frame):
            return controller(*model.measure(frame))[0]

        def straight(frame):
            return controller(*model.measure_reference(frame))[0]

        for frame in frames:       # the same twist both ways
            a, b = fast(frame), straight(frame)
            assert np.allclose(a, b, rtol=1e-3, atol=1e-4 * np.abs(b).max()), (a, b)
        fast(frames[0])
        t_fast = _median_ms(fast, frames, args.repeat)
        t_straight = _median_ms(straight, frames, max(args.repeat // 5, 5))
        rows.append((kernel_set, len(model.rows), t_fast, t_straight))
        if kernel_set == "default":
            result = {"update_ms": round(t_fast, 3), "baseline_ms": round(t_straight, 3)}
    shape = f"{experiment.camera.height}x{experiment.camera.width}"
    print(f"one 4-DOF update ({Path(args.spec).name}, {shape}, FFT "
          f"{servo.model.size}x{servo.model.size}), median of {args.repeat}")
    print(f"{'kernel set':<12}{'arrays':>8}{'update ms':>12}{'baseline ms':>14}{'speed-up':>10}")
    for name, n, a, b in rows:
        print(f"{name:<12}{n:>8}{a:>12.2f}{b:>14.2f}{b / a:>9.1f}x")
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores (timings scale with "
          f"it)")
    verdict = "meets" if result["update_ms"] <= TARGET_MS else "MISSES"
    print(f"target {TARGET_MS} ms per update (default kernels): {verdict}")
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
