#!/usr/bin/env python3
"""Wall time of the full 10,000-run grid study versus the same closed loop in python-control.

    python tests/benchmarks/bench_campaign.py [--pc-runs 30] [--seed 0]

In one run:

* ``study_wall_s``: ``simulate(spec, "grid")``'s ``wall_s`` (the generated controller and
  plant in the threaded C loop, 10,000 runs x 120 mm; the design, code generation and
  compilation are setup, reported separately);
* ``python_control_s_per_run``: the same closed loop as two python-control discrete-time
  ``nlsys`` (plant: the exact SE(3) step, output tip x plus the noise input; controller: the
  numpy :class:`~lie_reduce.design.reference.ReferenceController`) joined by ``interconnect``
  and run with ``input_output_response`` over the first ``--pc-runs`` runs of the grid with
  the same noise; the final x of each is checked against the C campaign.

* ``command_s``: the wall time of the whole command ``lie-reduce simulate SPEC --study grid``
  in a fresh interpreter (``python -m lie_reduce``, so the imports count, and the design is
  derived again: nothing of it is cached on disk; the compiled C is, by then, in the
  compile cache of :mod:`lie_reduce.simulation.native`), the median of ``--command-runs``,
  with its user + system CPU seconds beside it (the C loop's two threads count twice there).

The table is for people; the LAST line is one JSON object
``{"study_wall_s", "python_control_s_per_run", "speedup", "command_s"}`` (speedup =
python-control's time per run over the C campaign's). Targets (issue 6): ``study_wall_s`` <=
0.5 s on 2 cores, at least 100 times faster than python-control, ``command_s`` <= 5 s. Not
collected by pytest.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from lie_reduce.design import cached  # noqa: E402
from lie_reduce.design.reference import Memory, ReferenceController  # noqa: E402
from lie_reduce.simulation import plant, rng  # noqa: E402
from lie_reduce.studies import get_study, simulate  # noqa: E402
from lie_reduce.studies.campaign_studies import expand  # noqa: E402


def python_control_loop(design, kappa, length):
    """The closed loop as an interconnection of two discrete-time ``control.nlsys``."""
    import control
    controller = ReferenceController(design)
    n_q = len(controller.fl.state)

    def pack(m: Memory):
        return np.concatenate([m.estimate, m.covariance.ravel(), [m.u]])

    def unpack(x):
        return Memory(np.array(x[:n_q]), np.array(x[n_q:n_q + n_q * n_q]).reshape(n_q, n_q),
                      float(x[-1]))

    # plant: state = pose (R row-major, p), input u and noise, output y = x + noise
    plant_sys = control.nlsys(
        lambda t, x, u, params: plant.pose_vector(
            plant.step(plant.pose_matrix(x), u[0], kappa)),
        lambda t, x, u, params: np.array([x[9] + u[1]]),
        inputs=["u", "eta"], outputs=["y"], states=12, dt=1, name="needle")
    # controller: state = memory (q_hat, P, held u), input y, output u = step(memory, y).u
    ctrl_sys = control.nlsys(
        lambda t, x, y, params: pack(controller.step(unpack(x), y[0])[0]),
        lambda t, x, y, params: np.array([controller.step(unpack(x), y[0])[1]]),
        inputs=["y"], outputs=["u"], states=n_q + n_q * n_q + 1, dt=1, name="controller")
    loop = control.interconnect([plant_sys, ctrl_sys], inputs=["eta"], outputs=["y", "u"],
                                connections=[["needle.u", "controller.u"],
                                             ["controller.y", "needle.y"]])

    def run(g0, noise):
        # the controller is seeded from the first noisy measurement (3.4.1)
        m0 = controller.init(g0[9] + noise[0])
        x0 = np.concatenate([g0, pack(m0)])
        T = np.arange(length + 1)
        resp = control.input_output_response(loop, T, noise[None, :], x0)
        return resp.states[9, -1]
    return run


def whole_command(spec, runs: int):
    """Wall and CPU seconds of ``lie-reduce simulate SPEC --study grid`` in new processes."""
    walls, cpus = [], []
    for _ in range(runs):
        before = os.times()
        t = time.perf_counter()
        subprocess.run([sys.executable, "-m", "lie_reduce", "simulate", str(spec), "--study",
                        "grid"], cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        walls.append(time.perf_counter() - t)
        after = os.times()
        cpus.append(after.children_user - before.children_user
                    + after.children_system - before.children_system)
    order = np.argsort(walls)
    middle = int(order[len(order) // 2])
    return walls[middle], cpus[middle], walls


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--spec", default=str(ROOT / "derivations/needle_planar.yaml"))
    ap.add_argument("--pc-runs", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--command-runs", type=int, default=3)
    args = ap.parse_args(argv)

    t = time.perf_counter()
    design = cached(args.spec)
    t_design = time.perf_counter() - t
    t = time.perf_counter()
    simulate(design, "grid", runs=10, seed=args.seed)        # codegen + compile (or cache)
    t_build = time.perf_counter() - t
    walls = []
    for _ in range(3):
        result = simulate(design, "grid", seed=args.seed)
        walls.append(result.wall_s)
    study_wall = float(np.median(walls))
    out = result.to_json()
    print(f"design {t_design:.2f} s, codegen + compile/cache {t_build:.2f} s")
    print(f"grid study, C loop, {result.threads} threads: {out['runs']} runs, converged "
          f"{out['converged_fraction']:.4f}, diverged {out['diverged']}, nonfinite "
          f"{out['nonfinite']}; wall_s {study_wall:.3f} s (median of 3: "
          f"{', '.join(f'{w:.3f}' for w in walls)})")

    study = get_study("grid")
    kappa = result.controller_kappa
    table = expand(study, kappa, args.pc_runs)
    run = python_control_loop(design, kappa, study.length)
    t = time.perf_counter()
    finals = [run(table.g0[i], rng.uniform_noise(args.seed, int(table.run_index[i]),
                                                 study.length + 1, 1.0))
              for i in range(len(table))]
    pc_total = time.perf_counter() - t
    pc_per_run = pc_total / len(table)
    err = float(np.max(np.abs(np.array(finals) - result.x_end[:len(table)])))
    print(f"python-control nlsys/interconnect/input_output_response: {len(table)} runs in "
          f"{pc_total:.2f} s, {pc_per_run * 1e3:.1f} ms per run (max |x_end - C| = {err:.1e}); "
          f"10,000 runs would take {pc_per_run * 1e4:.0f} s")
    c_per_run = study_wall / out["runs"]
    speedup = pc_per_run / c_per_run
    print(f"C campaign: {c_per_run * 1e6:.1f} us per run; speedup {speedup:.0f}x")
    command_s, command_cpu, command_walls = whole_command(args.spec, args.command_runs)
    print(f"whole command (lie-reduce simulate SPEC --study grid, new process): {command_s:.2f} s "
          f"wall, {command_cpu:.2f} s CPU (median of {len(command_walls)}: "
          f"{', '.join(f'{w:.2f}' for w in command_walls)}); load average "
          f"{os.getloadavg()[0]:.1f}")
    print(json.dumps({"study_wall_s": study_wall, "python_control_s_per_run": pc_per_run,
                      "speedup": speedup, "command_s": command_s}))


if __name__ == "__main__":
    main()
