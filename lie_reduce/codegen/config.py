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

    Parameters
    ----------
    observer : {"ekf", "luenberger"} or None
        The observer of the generated controller; None takes the design's
        (``design.observer``).
    name : str or None
        The C identifier prefix; None takes the spec name (``needle_planar`` ->
        ``needle_planar_step``, ``NEEDLE_PLANAR_N_STATE``).
    length_unit, time_unit : str
        For the header's documentation (with ``time: insertion`` the sample is in length
        units of insertion and the input in rad per length unit).
    cc : str
        The compiler written into the Makefile.
    cflags : tuple of str
        Its flags (default :data:`CFLAGS`).
    serialise : bool
        Also write the ``.casadi`` files (``Function.save``).

    Raises
    ------
    ValueError
        For an unknown observer or a name that is not a C identifier.

    Examples
    --------
    >>> CodegenConfig(observer="luenberger").observer
    'luenberger'
    >>> CodegenConfig(name="a-b")
    Traceback (most recent call last):
    ...
    ValueError: 'a-b' is not a C identifier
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

    Attributes
    ----------
    name : str
        The C identifier prefix.
    observer : str
        ``"ekf"``, ``"luenberger"``, or ``"none"`` for reduce's memoryless feedback.
    out_dir : pathlib.Path
        The folder written.
    files : dict
        Role (``header``, ``source``, ``casadi_header``, ``casadi_source``, ``makefile``,
        ``casadi_step``, ``casadi_init``, ...) -> the path written.
    n_meas, n_state, n_input : int
        The lengths of the C API's measurement, state and input arrays.
    state_layout : tuple of str
        What each entry of the C ``state`` array holds.

    Examples
    --------
    >>> import tempfile
    >>> from lie_reduce.codegen import codegen
    >>> result = codegen("derivations/cart_line.yaml", tempfile.mkdtemp())
    >>> result.n_meas, result.n_state, result.n_input, result.state_layout
    (6, 1, 1, ('unused (the feedback has no memory)',))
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
        """The result as ``lie-reduce codegen --json`` prints it.

        Returns
        -------
        dict
            ``name``, ``observer``, ``out_dir``, ``files`` (role -> path), ``n_meas``,
            ``n_state``, ``n_input``, ``state_layout``.

        Examples
        --------
        >>> import tempfile
        >>> from lie_reduce.codegen import codegen
        >>> doc = codegen("derivations/cart_line.yaml", tempfile.mkdtemp()).to_json()
        >>> doc["name"], doc["files"]["header"].endswith("cart_line.h")
        ('cart_line', True)
        """
        return {"name": self.name, "observer": self.observer, "out_dir": str(self.out_dir),
                "files": {k: str(v) for k, v in self.files.items()},
                "n_meas": self.n_meas, "n_state": self.n_state, "n_input": self.n_input,
                "state_layout": list(self.state_layout)}
