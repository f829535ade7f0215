"""What to generate and what was generated: two small frozen dataclasses."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

OBSERVERS = ("ekf", "luenberger")

#: the flags the issue fixes for every generated file (and the Makefile uses)
CFLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2")


@dataclass(frozen=True)
class CodegenConfig:
    """Options of :func:`lie_reduce.codegen.codegen`.

    observer : ``"ekf"`` or ``"luenberger"``; None takes the design's (``design.observer``).
    name : C identifier prefix; None takes the spec name (``needle_planar`` ->
        ``needle_planar_step``, ``NEEDLE_PLANAR_N_STATE``).
    length_unit, time_unit : for the header's documentation (with ``time: insertion`` the
        sample is in length units of insertion and the input in rad per length unit).
    cc, cflags : compiler and flags written into the Makefile.
    serialise : also write the ``.casadi`` files (``Function.save``).
    """

    observer: str | None = None
    name: str | None = None
    length_unit: str = "mm"
    time_unit: str = "s"
    cc: str = "cc"
    cflags: tuple = CFLAGS
    serialise: bool = True

    def __post_init__(self):
        if self.observer is not None and self.observer not in OBSERVERS:
            raise ValueError(f"unknown observer {self.observer!r} (known: {', '.join(OBSERVERS)})")
        if self.name is not None and not (self.name.isidentifier() and self.name.isascii()):
            raise ValueError(f"{self.name!r} is not a C identifier")


@dataclass(frozen=True)
class CodegenResult:
    """What :func:`~lie_reduce.codegen.codegen` wrote.

    ``files`` maps a role (``header``, ``source``, ``casadi_header``, ``casadi_source``,
    ``makefile``, ``casadi_step``, ``casadi_init``) to the path written; ``state_layout`` names
    each entry of the C ``state`` array.
    """

    name: str
    observer: str
    out_dir: Path
    files: dict
    n_meas: int
    n_state: int
    n_input: int
    state_layout: tuple = field(default=())

    @property
    def c_sources(self) -> list:
        """The ``.c`` files to compile into the library."""
        return [self.files["source"], self.files["casadi_source"]]

    def to_json(self) -> dict:
        return {"name": self.name, "observer": self.observer, "out_dir": str(self.out_dir),
                "files": {k: str(v) for k, v in self.files.items()},
                "n_meas": self.n_meas, "n_state": self.n_state, "n_input": self.n_input,
                "state_layout": list(self.state_layout)}
