"""Local charts: named coordinates q on a group and the element g(q) they stand for.

A spec names a chart with ``chart: NAME``. The chart gives generalized coordinates in which the
reduced system can be written as the thesis does in (3.2)-(3.4).

Example
-------
>>> from lie_reduce.charts import get_chart
>>> chart = get_chart("zyx_fixed", "SE3")
>>> chart.coordinates
('x', 'y', 'z', 'alpha', 'beta', 'gamma')
>>> chart.element()[:3, 3].T
Matrix([[x, y, z]])
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import sympy as sp

from lie_reduce.errors import SpecError
from lie_reduce.trig import only_through_trig


def _rx(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _rot2(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, -s], [s, c]])


def _homogeneous(rotation, translation):
    n = rotation.shape[0]
    g = sp.eye(n + 1)
    g[:n, :n] = rotation
    g[:n, n] = translation
    return g


@dataclass(frozen=True)
class Chart:
    """A named chart on one group: coordinates and the map q -> g(q) (sympy).

    Attributes
    ----------
    name : str
        The chart's name in a spec's ``chart:`` (``"zyx_fixed"``, ``"planar"``, ``"angle"``).
    group : str
        The group it is a chart of, ``"SE3"``, ``"SO3"``, ``"SE2"`` or ``"SO2"``.
    coordinates : tuple of str
        The coordinate names, in order.
    build : callable
        ``build(*coordinates)`` -> the sympy matrix g(q).
    domain : str
        Where the chart is a diffeomorphism, in words, for reports.

    Examples
    --------
    >>> chart = get_chart("angle", "SO2")
    >>> chart.coordinates, chart.domain
    (('theta',), 'theta mod 2 pi')
    """

    name: str
    group: str
    coordinates: tuple
    build: Callable
    domain: str

    def symbols(self) -> tuple:
        """The coordinates as real sympy symbols, in order.

        Returns
        -------
        tuple of sympy.Symbol
            One real symbol per name of :attr:`coordinates`.

        Examples
        --------
        >>> get_chart("planar", "SE2").symbols()
        (x, y, theta)
        """
        return tuple(sp.Symbol(c, real=True) for c in self.coordinates)

    def element(self) -> sp.Matrix:
        """The group element g(q) as a homogeneous (or rotation) matrix in the coordinates.

        Returns
        -------
        sympy.Matrix
            g(q), in the symbols of :meth:`symbols`.

        Examples
        --------
        >>> get_chart("planar", "SE2").element()
        Matrix([
        [cos(theta), -sin(theta), x],
        [sin(theta),  cos(theta), y],
        [         0,           0, 1]])
        """
        return self.build(*self.symbols())

    def angular(self) -> tuple:
        """Per coordinate, True when g(q) sees it only through its sine and cosine (an angle,
        wrapped to (-pi, pi] in errors and immersed as (cos, sin) by the fiber observer).

        Returns
        -------
        tuple of bool
            One entry per chart coordinate.

        Examples
        --------
        >>> get_chart("planar", "SE2").angular()
        (False, False, True)
        """
        g = self.element()
        return tuple(all(only_through_trig(e, a) for e in g) for a in self.symbols())


def _zyx_se3(x, y, z, alpha, beta, gamma):
    # Z-Y-X fixed angles, R = Rx(alpha) Ry(beta) Rz(gamma), as in thesis 3.2
    return _homogeneous(_rx(alpha) * _ry(beta) * _rz(gamma), sp.Matrix([x, y, z]))


def _zyx_so3(alpha, beta, gamma):
    return _rx(alpha) * _ry(beta) * _rz(gamma)


CHARTS = {
    ("zyx_fixed", "SE3"): Chart("zyx_fixed", "SE3", ("x", "y", "z", "alpha", "beta", "gamma"),
                                _zyx_se3, "beta in (-pi/2, pi/2)"),
    ("zyx_fixed", "SO3"): Chart("zyx_fixed", "SO3", ("alpha", "beta", "gamma"), _zyx_so3,
                                "beta in (-pi/2, pi/2)"),
    ("planar", "SE2"): Chart("planar", "SE2", ("x", "y", "theta"),
                             lambda x, y, t: _homogeneous(_rot2(t), sp.Matrix([x, y])),
                             "theta mod 2 pi"),
    ("angle", "SO2"): Chart("angle", "SO2", ("theta",), _rot2, "theta mod 2 pi"),
}


#: the charts' rotation angles (radians); the other coordinates are lengths in the spec's unit
ANGLE_COORDINATES = frozenset(c for chart in CHARTS.values() for c in chart.coordinates
                              if c not in ("x", "y", "z"))


def get_chart(name: str, group: str) -> Chart:
    """The chart ``name`` on ``group``.

    Parameters
    ----------
    name : str
        A chart name, as in a spec's ``chart:``.
    group : str
        The spec's group name, ``"SE3"``, ``"SO3"``, ``"SE2"`` or ``"SO2"``.

    Returns
    -------
    Chart
        The chart.

    Raises
    ------
    SpecError
        For an unknown name or one that is not a chart of ``group``, naming those that are.

    Examples
    --------
    >>> get_chart("zyx_fixed", "SO3").coordinates
    ('alpha', 'beta', 'gamma')
    >>> get_chart("planar", "SO3")
    Traceback (most recent call last):
    ...
    lie_reduce.errors.SpecError: chart: chart 'planar' is for SE2, not SO3 (charts on SO3: ...)
    """
    chart = CHARTS.get((name, group))
    if chart is not None:
        return chart
    fitting = sorted(n for (n, g) in CHARTS if g == group)
    if any(n == name for (n, _g) in CHARTS):
        groups = sorted(g for (n, g) in CHARTS if n == name)
        raise SpecError(f"chart '{name}' is for {', '.join(groups)}, not {group} "
                        f"(charts on {group}: {', '.join(fitting)})", field="chart")
    raise SpecError(f"unknown chart '{name}' (charts on {group}: {', '.join(fitting)})",
                    field="chart")
