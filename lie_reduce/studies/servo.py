"""``lie_reduce.servo``: one experiment set of kernel-based visual servoing (thesis 6.4).

The public function behind ``lie-reduce servo SPEC [--trials N] [--seed S] [--kernels NAME]``:
random starts drawn as the spec's ``kbvs:`` block says (like the thesis's offsets), each servoed
to the goal view with the named kernel set (``default``: the spec's kernels that converge;
``thesis``: the thesis's own), pixel noise on. The same trials as the ``kbvs`` study kind of
``lie-reduce simulate``.

Example
-------
>>> import lie_reduce
>>> result = lie_reduce.servo("derivations/kbvs_depth.yaml", trials=1)   # doctest: +SKIP
>>> result.to_json()["converged"]                                          # doctest: +SKIP
1
"""
from __future__ import annotations

from lie_reduce.check import as_spec
from lie_reduce.studies.kbvs import KbvsResult, run

__all__ = ["servo"]


def servo(spec, trials: int | None = None, seed: int = 0, kernels: str = "default",
          progress=None, save=None) -> KbvsResult:
    """Run ``trials`` servo trials (default: the spec's, 10) of ``spec`` with ``kernels``.

    Parameters
    ----------
    spec : path, YAML text or TaskSpec with a ``kbvs:`` block
    trials : number of random starts; None: the spec's ``trials`` study entry or 10
    seed : fixes the starts and the pixel noise (bit-for-bit repeatable)
    kernels : a kernel set of the spec's ``kbvs.kernel_sets`` (``default``, ``thesis``)
    progress : optional ``callback(done, total)``
    save : optional ``.npz`` path; the figure of the Lyapunov functions and errors against
        frames (as Figures 6.3 to 6.11) is written beside it as ``.png``

    Returns
    -------
    KbvsResult : ``to_json()`` has ``experiment``, ``trials``, ``converged``,
        ``initial_error`` and ``final_error`` (``mean``, ``std`` per kind: ``position_cm``,
        ``roll_deg``) and per-trial ``rows``.
    """
    task_spec = as_spec(spec)
    entry = dict((task_spec.blocks.get("study") or {}).get("trials") or {})
    entry = {k: v for k, v in entry.items() if k in ("trials", "jacobian")}
    entry.update(kind="kbvs", kernels=str(kernels))
    return run(task_spec, "servo", entry, runs=trials, seed=seed, progress=progress, save=save)
