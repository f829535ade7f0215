"""Shared by the corpus and equivariance tests: per-spec marks and a time limit on reduce."""
from __future__ import annotations

import os
import signal
import threading

import pytest

#: LIE_REDUCE_SLOW=1 runs the specs the modules skip by default
RUN_SLOW = os.environ.get("LIE_REDUCE_SLOW", "") not in ("", "0")
#: a reduction that runs longer than this is aborted (SIGALRM) and reported as a failure
REDUCE_LIMIT_S = 120 if RUN_SLOW else 60


class ReduceTimeout(Exception):
    """A reduction ran past REDUCE_LIMIT_S."""


def spec_params(paths, check: str, xfail: dict, slow: dict) -> list:
    """pytest params of ``paths``: skipped when slow (unless RUN_SLOW), else strictly xfailed
    where ``xfail[stem]`` names ``check`` or ``"*"``."""
    out = []
    for path in paths:
        marks = []
        reasons = xfail.get(path.stem, {})
        reason = reasons.get("*") or reasons.get(check)
        if path.stem in slow and not RUN_SLOW:
            marks.append(pytest.mark.skip(reason=f"slow: {slow[path.stem]} "
                                                 f"(LIE_REDUCE_SLOW=1 runs it)"))
        elif reason:
            marks.append(pytest.mark.xfail(strict=True, reason=reason))
        out.append(pytest.param(path, id=path.stem, marks=marks))
    return out


def with_alarm(seconds: float, fn, *args):
    """``fn(*args)``, aborted with ReduceTimeout after ``seconds`` (main thread only)."""
    if threading.current_thread() is not threading.main_thread() or not hasattr(signal,
                                                                                "SIGALRM"):
        return fn(*args)

    def on_alarm(_signum, _frame):
        raise ReduceTimeout(f"reduce did not finish in {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        return fn(*args)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
