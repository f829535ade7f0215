"""One memo for what is derived from a spec file, keyed by its resolved path and modification time.

A design takes seconds (the needle's about 5 s), and the coupled observer built on it and the
C compiled from that take more; the studies, ``codegen`` and the tests of one process ask for
them again and again. :func:`per_file` derives each once per (spec file, what): editing the
file changes its modification time, so the next call derives again. A spec given as YAML text
(or a :class:`~lie_reduce.spec.TaskSpec` not read from a file) is never memoised.

:func:`lie_reduce.design.cached` is the design; the coupled observer
(:func:`lie_reduce.observers.coupled.coupled_observer`) and its compiled C
(:func:`lie_reduce.codegen.observer.compiled_observer`) use the same memo under their own
``what``.

Example
-------
>>> calls = []
>>> def build():
...     calls.append(1)
...     return len(calls)
>>> per_file("derivations/cart_line.yaml", "example", build), per_file(
...     "derivations/cart_line.yaml", "example", build)
(1, 1)
>>> per_file("name: not a file", "example", build)       # YAML text: derived every time
2
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Callable

__all__ = ["file_key", "per_file"]

_MEMO: dict = {}


def file_key(path) -> tuple | None:
    """``(resolved path, modification time in ns)`` of the spec file ``path``; None when
    ``path`` is not a path (a str or os.PathLike) naming an existing file.

    Parameters
    ----------
    path : str, os.PathLike or anything else
        A spec file's path (YAML text, a TaskSpec or a Design give None).

    Returns
    -------
    tuple or None

    Examples
    --------
    >>> key = file_key("derivations/cart_line.yaml")
    >>> key[0].endswith("cart_line.yaml"), isinstance(key[1], int), file_key("name: x")
    (True, True, None)
    """
    if not isinstance(path, (str, os.PathLike)) or not Path(path).is_file():
        return None
    resolved = Path(path).resolve()
    return str(resolved), resolved.stat().st_mtime_ns


def per_file(path, what, build: Callable[[], object]):
    """``build()``, once per spec file ``path`` (as it is now) and ``what`` (any hashable
    naming the thing built); ``build()`` on every call when ``path`` names no file.

    Parameters
    ----------
    path : str, os.PathLike or anything else
        The spec file the thing is derived from (see :func:`file_key`).
    what : hashable
        What is built (``"design"``, ``("observer", name)``, ...): one memo entry each.
    build : callable
        Called without arguments to derive it.

    Returns
    -------
    object
        What ``build()`` returned, now or on an earlier call for the same file as it is.

    Examples
    --------
    >>> calls = []
    >>> per_file("derivations/cart_line.yaml", "docs", lambda: calls.append(1) or len(calls))
    1
    >>> per_file("derivations/cart_line.yaml", "docs", lambda: calls.append(1) or len(calls))
    1
    """
    key = file_key(path)
    if key is None:
        return build()
    key = (*key, what)
    if key not in _MEMO:
        _MEMO[key] = build()
    return _MEMO[key]
