"""The spec's ``design:`` and ``uncertain:`` blocks, read and checked into plain numbers.

Numbers may be constant expressions of the parameters (``-12*kappa``), parsed by the spec's
expression language and evaluated at the parameter values.
"""
from __future__ import annotations

from dataclasses import dataclass

from lie_reduce.errors import SpecError
from lie_reduce.expressions import parse_expression
from lie_reduce.integrators import METHODS

DESIGN_FIELDS = ("step", "poles", "lqr", "observer", "observer_poles", "noise", "process_noise",
                 "input_limit", "s_limit", "gains", "ekf_initial_std", "ekf_process_std",
                 "ekf_substeps", "ekf_integrator", "ekf_estimate", "demand_limits")
OBSERVERS = ("ekf", "luenberger")
#: one-step integrators of the EKF's model; fewer stages cost fewer trigonometric calls
EKF_INTEGRATORS = tuple(METHODS)      # ("rk4", "midpoint", "euler")


@dataclass(frozen=True)
class DesignOptions:
    """The ``design:`` and ``uncertain:`` blocks of a spec as numbers (``derivations/README.md``
    documents each field); build it with :func:`read_options`.

    Attributes
    ----------
    step : float
        The sample interval over which the input is held (1 mm of insertion for the needle).
    poles : tuple of float or None
        Continuous-time poles of A - BK, one per linearised state (None: -k (1, 1.1, ...)).
    lqr : tuple or None
        ``(Q diagonal, R)`` of an LQR design instead of poles.
    observer : str
        ``"ekf"`` or ``"luenberger"``.
    observer_poles : tuple of float or None
        Poles of the Luenberger observer (None: LQG gains for the measurement noise).
    noise : float
        Bound of the uniform measurement noise (variance noise**2 / 3).
    process_noise : tuple of float or None
        Process noise density of the Luenberger observer's LQG design.
    input_limit : float or None
        The saturation |u| <= input_limit.
    s_limit : float
        The fraction of the invertible range that the saturated estimate may use (3.4.1).
    gains : tuple of float or None
        Numeric gains K1..Kk to certify over the uncertain interval.
    ekf_initial_std, ekf_process_std : tuple of float or None
        Per reduced coordinate, the EKF's initial and per-sample standard deviations.
    ekf_substeps : int
        Integrator steps per sample in the EKF's model (1 to 64).
    ekf_integrator : str
        ``"rk4"``, ``"midpoint"`` or ``"euler"``.
    ekf_estimate : tuple of str
        Parameters the EKF estimates as random walks.
    demand_limits : tuple or None
        Per s_j, the bound on the demanded s_j (None entries: no bound).
    uncertain : tuple or None
        ``(parameter name, low, high)`` of the ``uncertain:`` block.

    Examples
    --------
    >>> from lie_reduce import load_spec
    >>> options = read_options(load_spec("derivations/needle_planar.yaml"))
    >>> options.step, options.observer, options.ekf_integrator, options.input_limit
    (1.0, 'ekf', 'midpoint', 0.5)
    """
    step: float = 1.0
    poles: tuple | None = None
    lqr: tuple | None = None            # (Q diagonal, R)
    observer: str = "ekf"
    observer_poles: tuple | None = None
    noise: float = 1.0
    process_noise: tuple | None = None
    input_limit: float | None = None
    s_limit: float = 0.95
    gains: tuple | None = None
    ekf_initial_std: tuple | None = None   # per reduced coordinate, for the EKF's P0
    ekf_process_std: tuple | None = None   # per reduced coordinate and sample
    ekf_substeps: int = 4               # integrator steps per sample in the EKF's model
    ekf_integrator: str = "rk4"         # rk4, midpoint or euler
    ekf_estimate: tuple = ()            # parameter names the EKF estimates (random walks)
    demand_limits: tuple | None = None  # per s_j, |demanded s_j| bound or None (nested sat.)
    uncertain: tuple | None = None      # (parameter name, low, high)


def read_options(spec) -> DesignOptions:
    """Read ``design:`` / ``uncertain:`` of ``spec``; SpecError naming the field on misuse.

    Parameters
    ----------
    spec : TaskSpec
        A loaded spec; its ``design:`` block may be absent (every field has a default).

    Returns
    -------
    DesignOptions
        The fields as numbers, constant expressions of the parameters evaluated.

    Raises
    ------
    SpecError
        For an unknown field, a value of the wrong kind or out of range, naming the field.

    Examples
    --------
    >>> from lie_reduce import load_spec
    >>> read_options(load_spec("derivations/needle_robust.yaml")).uncertain
    ('kappa', 0.006557377049180328, 0.009836065573770493)
    """
    block = dict(spec.blocks.get("design", {}))
    shapes = {name: () for name in spec.parameters}
    values = spec.parameter_values(exact=True)
    env = spec.parameter_symbols()

    def fail(msg, *where):
        return SpecError(msg, file=spec.file, field=".".join(map(str, where)))

    def number(value, *where):
        try:
            e = parse_expression(value, shapes, field=".".join(map(str, where)))
            out = e.to_sympy(env).xreplace(values)
            return float(out)
        except SpecError as exc:
            raise exc.located(file=spec.file) from None
        except TypeError:
            raise fail(f"{value!r} is not a number", *where) from None

    def numbers(value, *where):
        if not isinstance(value, (list, tuple)) or not value:
            raise fail("expected a list of numbers", *where)
        return tuple(number(v, *where, i) for i, v in enumerate(value))

    for key in block:
        if key not in DESIGN_FIELDS:
            raise fail(f"unknown field '{key}' (known: {', '.join(DESIGN_FIELDS)})",
                       "design", key)
    out = {}
    for key in ("step", "noise", "input_limit", "s_limit"):
        if key in block:
            out[key] = number(block[key], "design", key)
            if out[key] <= 0:
                raise fail("must be positive", "design", key)
    for key in ("poles", "observer_poles", "gains", "process_noise", "ekf_initial_std",
                "ekf_process_std"):
        if key in block:
            out[key] = numbers(block[key], "design", key)
    for key in ("poles", "observer_poles"):
        if key in out and any(p >= 0 for p in out[key]):
            raise fail("poles must be negative (stable, in 1/time units)", "design", key)
    if "ekf_substeps" in block:
        value = block["ekf_substeps"]
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 64:
            raise fail("expected a whole number of integrator steps from 1 to 64", "design",
                       "ekf_substeps")
        out["ekf_substeps"] = value
    if "ekf_integrator" in block:
        if block["ekf_integrator"] not in EKF_INTEGRATORS:
            raise fail(f"unknown integrator {block['ekf_integrator']!r} (known: "
                       f"{', '.join(EKF_INTEGRATORS)})", "design", "ekf_integrator")
        out["ekf_integrator"] = block["ekf_integrator"]
    if "ekf_estimate" in block:
        names = block["ekf_estimate"]
        if not isinstance(names, (list, tuple)) or not all(isinstance(n, str) for n in names):
            raise fail("expected a list of parameter names, e.g. [kappa]", "design",
                       "ekf_estimate")
        for name in names:
            if name not in spec.parameters:
                raise fail(f"'{name}' is not a parameter (parameters: "
                           f"{', '.join(spec.parameters)})", "design", "ekf_estimate")
        if len(set(names)) != len(names):
            raise fail("a parameter is named twice", "design", "ekf_estimate")
        out["ekf_estimate"] = tuple(names)
    if block.get("demand_limits") is not None:      # null: no bounds (a variant may say so)
        value = block["demand_limits"]
        if not isinstance(value, (list, tuple)) or not value:
            raise fail("expected a list with one entry per linearised state: a positive "
                       "bound on the demanded s_j, or null for none", "design", "demand_limits")
        limits = tuple(None if v is None else number(v, "design", "demand_limits", i)
                       for i, v in enumerate(value))
        if any(v is not None and v <= 0 for v in limits):
            raise fail("bounds must be positive (or null)", "design", "demand_limits")
        out["demand_limits"] = limits
    if "lqr" in block:
        lqr = block["lqr"]
        if not isinstance(lqr, dict) or set(lqr) != {"Q", "R"}:
            raise fail("expected {Q: [diagonal weights], R: weight}", "design", "lqr")
        out["lqr"] = (numbers(lqr["Q"], "design", "lqr", "Q"), number(lqr["R"], "design",
                                                                        "lqr", "R"))
    if "observer" in block:
        if block["observer"] not in OBSERVERS:
            raise fail(f"unknown observer {block['observer']!r} (known: {', '.join(OBSERVERS)})",
                       "design", "observer")
        out["observer"] = block["observer"]
    if "uncertain" in spec.blocks:
        unc = dict(spec.blocks["uncertain"])
        if len(unc) != 1:
            raise fail("name exactly one uncertain parameter, e.g. 'kappa: [a, b]'",
                       "uncertain")
        (name, interval), = unc.items()
        if name not in spec.parameters:
            raise fail(f"'{name}' is not a parameter (parameters: {', '.join(spec.parameters)})",
                       "uncertain", name)
        low, high = numbers(interval, "uncertain", name)[:2] if len(interval) == 2 else \
            (None, None)
        if low is None or not low < high:
            raise fail("expected an interval [low, high] with low < high", "uncertain", name)
        out["uncertain"] = (name, low, high)
    return DesignOptions(**out)
