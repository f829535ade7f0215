"""Routh-Hurwitz analysis of the robust normal form over an uncertain parameter's interval.

The closed loop of the robust coordinates has the characteristic polynomial (3.12) in the
gains K1..Kk and the parameter p. Its Hurwitz conditions (no division by expressions of unknown
sign) are decided over the whole interval exactly: the spec's gains are certified or the value
of p where they fail is named; the gain region valid for every p in the interval is derived;
and certified gains are proposed.
"""
from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from lie_reduce.design.robust import RobustForm
from lie_reduce.design.robust_gains import (Certificate, GainRegion, NoCertifiedGains,
                                            certify, gain_region, propose_gains)
from lie_reduce.design.routh import hurwitz_conditions, routh_array


@dataclass(frozen=True)
class RobustAnalysis:
    """The Routh-Hurwitz analysis of a :class:`RobustForm` over the parameter's interval.

    Attributes
    ----------
    form : RobustForm
        The robust normal form analysed.
    conditions : tuple of sympy relationals
        Its Hurwitz conditions ``expr > 0``, gains and parameter symbolic.
    interval : tuple of float
        (low, high) of the parameter.
    gains : dict or None
        The spec's gains, symbol -> float (None when the spec gives none).
    certificate : Certificate or None
        Whether those gains are stable over the whole interval.
    region : GainRegion
        The gains stable for every parameter value in the interval.
    proposal : Proposal or None
        Certified gains proposed, or None when none was found.

    Examples
    --------
    >>> from lie_reduce.design.robust import robust_normal_form
    >>> import sympy as sp
    >>> x, v, p = sp.symbols("x v p", real=True)
    >>> form = robust_normal_form((x, v), (v, -p * x), (0, 1), x, p)
    >>> analysis = robust_analysis(form, (0.5, 2.0), gains=[1.0, 1.0])
    >>> analysis.conditions, analysis.certificate.certified
    ((K1 + p > 0, K2 > 0), True)
    """
    form: RobustForm
    conditions: tuple               # sympy relationals, gains and parameter symbolic
    interval: tuple                 # (low, high) floats
    gains: dict | None              # the spec's gains, symbol -> float
    certificate: Certificate | None
    region: GainRegion
    proposal: object | None         # a Proposal, or None when none was found

    def to_json(self) -> dict:
        """The analysis as JSON-ready data.

        Returns
        -------
        dict
            ``polynomial``, ``variable``, ``conditions`` and ``robust`` (parameter, interval,
            gains, certified, failing_value, failing_condition, gain_region, proposed).

        Examples
        --------
        >>> from lie_reduce.design.robust import robust_normal_form
        >>> import sympy as sp
        >>> x, v, p = sp.symbols("x v p", real=True)
        >>> form = robust_normal_form((x, v), (v, -p * x), (0, 1), x, p)
        >>> analysis = robust_analysis(form, (0.5, 2.0), gains=[1.0, 1.0])
        >>> analysis.to_json()["robust"]["gain_region"]
        ['2*K1 + 1 > 0', 'K2 > 0']
        """
        robust = {"parameter": str(self.form.parameter), "interval": list(self.interval),
                  "gains": ({str(k): v for k, v in self.gains.items()} if self.gains else {}),
                  "certified": bool(self.certificate.certified) if self.certificate else False,
                  "failing_value": self.certificate.failing_value if self.certificate else None,
                  "failing_condition": (str(self.certificate.failing_condition)
                                        if self.certificate and
                                        self.certificate.failing_condition is not None else None),
                  "gain_region": [str(c) for c in self.region.conditions],
                  "proposed": ({str(k): float(v) for k, v in self.proposal.gains.items()}
                               if self.proposal else None)}
        return {"polynomial": str(self.form.polynomial), "variable": str(self.form.variable),
                "conditions": [str(c) for c in self.conditions], "robust": robust}

    def text(self) -> str:
        """The analysis for people, as ``lie-reduce design`` prints it.

        Returns
        -------
        str
            A few lines: the polynomial, the conditions, the certificate, the region, the proposal.

        Examples
        --------
        >>> from lie_reduce.design.robust import robust_normal_form
        >>> import sympy as sp
        >>> x, v, p = sp.symbols("x v p", real=True)
        >>> form = robust_normal_form((x, v), (v, -p * x), (0, 1), x, p)
        >>> analysis = robust_analysis(form, (0.5, 2.0), gains=[1.0, 1.0])
        >>> print(analysis.text())
        Routh-Hurwitz  K1 + K2*lam + lam**2 + p = 0 in lam
          stable iff K1 + p > 0 and K2 > 0
          gains K1 = 1, K2 = 1: certified for every p in [0.5, 2]
          gains valid for all p in the interval: 2*K1 + 1 > 0 and K2 > 0
          proposed certified gains: K1 = 1, K2 = 1
        """
        lines = [f"Routh-Hurwitz  {self.form.polynomial} = 0 in {self.form.variable}",
                 "  stable iff " + " and ".join(map(str, self.conditions))]
        p = self.form.parameter
        lo, hi = self.interval
        if self.certificate is not None:
            gains = ", ".join(f"{k} = {v:g}" for k, v in self.gains.items())
            if self.certificate.certified:
                lines.append(f"  gains {gains}: certified for every {p} in [{lo:.6g}, {hi:.6g}]")
            else:
                lines.append(f"  gains {gains}: FAIL at {p} = {self.certificate.failing_value:.6g}"
                             f" ({self.certificate.failing_condition})")
        lines.append(f"  gains valid for all {p} in the interval: "
                     + " and ".join(map(str, self.region.conditions)))
        if self.proposal:
            lines.append("  proposed certified gains: " + ", ".join(
                f"{k} = {float(v):.6g}" for k, v in self.proposal.gains.items()))
        return "\n".join(lines)


def robust_analysis(form: RobustForm, interval, gains=None) -> RobustAnalysis:
    """Conditions, certificate of ``gains`` (a list in the order K1..Kk), region, proposal.

    Parameters
    ----------
    form : RobustForm
        From :func:`~lie_reduce.design.robust.robust_normal_form`.
    interval : (low, high)
        The parameter's interval.
    gains : sequence of float, optional
        Gains to certify, in the order K1..Kk.

    Returns
    -------
    RobustAnalysis
        The conditions, the certificate of ``gains``, the gain region and a proposal.

    Examples
    --------
    >>> from lie_reduce.design.robust import robust_normal_form
    >>> import sympy as sp
    >>> x, v, p = sp.symbols("x v p", real=True)
    >>> form = robust_normal_form((x, v), (v, -p * x), (0, 1), x, p)
    >>> robust_analysis(form, (0.5, 2.0)).region.conditions
    (2*K1 + 1 > 0, K2 > 0)
    """
    low, high = (float(x) for x in interval)
    p = form.parameter
    positive = (p,) if low > 0 else ()
    conditions = tuple(hurwitz_conditions(form.polynomial, form.variable, positive))
    # the Routh array is built too: its zero-pivot / zero-row handling is checked by tests, and
    # agreeing with the Hurwitz form on the sign pattern is a cross-check of both
    routh_array(form.polynomial, form.variable)
    bounds = (sp.nsimplify(low, rational=True), sp.nsimplify(high, rational=True))
    spec_gains = dict(zip(form.gains, gains)) if gains is not None else None
    certificate = certify(conditions, p, bounds, spec_gains) if spec_gains else None
    region = gain_region(conditions, p, bounds, form.gains)
    try:
        proposal = propose_gains(conditions, p, bounds, form.gains, nominal=spec_gains,
                                 poly=form.polynomial, variable=form.variable)
    except NoCertifiedGains:
        proposal = None
    return RobustAnalysis(form, conditions, (low, high), spec_gains, certificate, region,
                          proposal)
