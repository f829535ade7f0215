"""Compile a generated controller with the system compiler and call it through ctypes.

Use::

    from lie_reduce.codegen import codegen
    from lie_reduce.codegen.loader import load
    c = load(codegen("derivations/needle_planar.yaml", "out"))
    state = c.init(-2.9)
    state, u, code = c.step(state, -2.8)      # code 0: apply u over the next 1 mm
"""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from lie_reduce.codegen.config import CFLAGS, CodegenResult

__all__ = ["CompiledController", "compile_shared", "compile_result", "load"]


def compiler() -> str:
    """``$CC``, else ``cc`` on PATH; RuntimeError if there is none."""
    cc = os.environ.get("CC") or shutil.which("cc") or shutil.which("gcc")
    if not cc:
        raise RuntimeError("no C compiler found (set CC)")
    return cc


def compile_shared(sources, out: Path, flags=CFLAGS, extra=()) -> Path:
    """``cc FLAGS -fPIC -shared SOURCES -o OUT -lm``; RuntimeError with the compiler's output."""
    cmd = [compiler(), *flags, *extra, "-fPIC", "-shared", *map(str, sources), "-o", str(out),
           "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stderr}")
    return out


class CompiledController:
    """``init(meas0) -> state`` and ``step(state, meas) -> (state, input, code)`` in C.

    ``state`` is a numpy array of ``n_state`` doubles, copied on every call (the caller's
    array is never modified). With one measurement and one input, ``meas`` may be a float
    and ``input`` is returned as a float.
    """

    def __init__(self, library: Path, result: CodegenResult):
        self.library = Path(library)
        self.result = result
        # a TemporaryDirectory holding the library, if it is this object's own: removed when
        # the object goes (set by whoever compiled it there)
        self.workdir = None
        self.n_meas, self.n_state, self.n_input = result.n_meas, result.n_state, result.n_input
        self._lib = ctypes.CDLL(str(self.library))
        dbl = ctypes.POINTER(ctypes.c_double)
        self._init = getattr(self._lib, f"{result.name}_init")
        self._init.argtypes, self._init.restype = [dbl, dbl], None
        self._step = getattr(self._lib, f"{result.name}_step")
        self._step.argtypes, self._step.restype = [dbl, dbl, dbl], ctypes.c_int
        self._dbl = dbl

    def _vector(self, values, n, what) -> np.ndarray:
        a = np.ascontiguousarray(np.asarray(values, dtype=np.float64).ravel()).copy()
        if a.size != n:
            raise ValueError(f"{what} has {a.size} entries, expected {n}")
        return a

    def init(self, meas0) -> np.ndarray:
        y = self._vector(meas0, self.n_meas, "meas0")
        state = np.zeros(self.n_state)
        self._init(state.ctypes.data_as(self._dbl), y.ctypes.data_as(self._dbl))
        return state

    def step(self, state, meas):
        """One sample. On a non-zero code the returned state equals the one passed in and
        the input is NaN (the C function writes nothing: hold the previous input)."""
        s = self._vector(state, self.n_state, "state")
        y = self._vector(meas, self.n_meas, "meas")
        u = np.full(self.n_input, np.nan)
        code = self._step(s.ctypes.data_as(self._dbl), y.ctypes.data_as(self._dbl),
                          u.ctypes.data_as(self._dbl))
        return s, (float(u[0]) if self.n_input == 1 else u), int(code)


def compile_result(result: CodegenResult, build_dir=None, flags=CFLAGS,
                   prefix: str = "lie_reduce_cg_") -> Path:
    """Compile a code generation result's sources into one shared library.

    The one compile step of :func:`load` and of the observer's ``load_observer``: the
    library is ``lib<name>_<observer>.so``, built with the result's folder on the include
    path.

    Parameters
    ----------
    result : CodegenResult
        What ``codegen`` wrote (its ``c_sources``, ``out_dir``, ``name``, ``observer``).
    build_dir : path-like, optional
        Where the library goes (created if missing); a fresh temporary directory if omitted.
    flags : sequence of str
        The compiler flags (default :data:`~lie_reduce.codegen.config.CFLAGS`).
    prefix : str
        The name prefix of the temporary directory.

    Returns
    -------
    pathlib.Path
        The shared library.
    """
    build = Path(build_dir) if build_dir else Path(tempfile.mkdtemp(prefix=prefix))
    build.mkdir(parents=True, exist_ok=True)
    return compile_shared(result.c_sources, build / f"lib{result.name}_{result.observer}.so",
                          flags, extra=(f"-I{result.out_dir}",))


def load(result: CodegenResult, build_dir=None, flags=CFLAGS) -> CompiledController:
    """Compile ``result``'s sources into a shared library (in a fresh temporary directory
    unless ``build_dir`` is given) and load it."""
    return CompiledController(compile_result(result, build_dir, flags), result)
