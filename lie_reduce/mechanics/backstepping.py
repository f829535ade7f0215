"""Integrator backstepping from the task-reduced kinematic controller to shape torques (5.5.3).

The task reduction of the kinematics ``xi = X nu`` gives ``dr/dt = F(r) nu`` on B = G/H (F's
columns are the reduced fields of the virtual twists) and a kinematic law ``nu = phi_kin(r)``
(the nominal virtual inputs held at their values, the others reduce's certified feedback) with
``d phi_B/dt = rate_kin(r) <= 0`` along it. With ``z = nu - phi_kin(r)`` and
``V = phi_B(r) + |z|^2 / 2`` the law

    u = d nu/dt = (d phi_kin/dr) F(r) nu - F(r)^T grad phi_B - k_b z

gives ``dV/dt = rate_kin(r) - k_b |z|^2 <= 0``, proven symbolically below for whatever system
and task the spec gives. The torques follow from the change of inputs,
``tau = M Bm^-1 (u - dBm/dt sigma_dot) + h``. The closed loop in (r, z) is autonomous (the
torques realise u exactly for every shape), so LaSalle applies on B x R^m: trajectories in a
bounded sublevel set of V converge to the largest invariant set in {rate_kin = 0, z = 0},
which is the kinematic controller's invariant set with nu = phi_kin.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lie_reduce.reduction.dynamics import reduce_fields
from lie_reduce.reduction.invariant_set import STABILITY_TOL, null_columns


@dataclass(frozen=True)
class Backstepping:
    """The torque law, its Lyapunov function and certificate (expressions in r, sigma, nu)."""

    gain: sp.Expr
    nu: tuple                    # sympy symbols of the virtual inputs (named as in the spec)
    fields: dict                 # virtual input -> reduced field f_i(r)
    kinematic_law: dict          # virtual input -> phi_kin_i(r)
    virtual_rate: tuple          # u(r, nu) = d nu/dt
    torque: tuple                # tau(r, sigma, sigma_dot)
    lyapunov: sp.Expr            # V(r, nu)
    lyapunov_rate: sp.Expr       # dV/dt along the closed loop, simplified
    certified: bool              # dV/dt = rate_kin - k_b |z|^2 proven, and rate_kin <= 0 proven
    equilibria: tuple            # of dict: point r, nu, stability
    argument: str

    def to_json(self) -> dict:
        return {"gain": str(self.gain), "virtual_inputs": [str(s) for s in self.nu],
                "fields": {n: [str(e) for e in f] for n, f in self.fields.items()},
                "kinematic_law": {n: str(e) for n, e in self.kinematic_law.items()},
                "virtual_rate": [str(e) for e in self.virtual_rate],
                "torque": [str(e) for e in self.torque],
                "lyapunov": str(self.lyapunov), "lyapunov_rate": str(self.lyapunov_rate),
                "certified": self.certified, "equilibria": list(self.equilibria),
                "argument": self.argument}


def backstep(shape, reduction, values: dict) -> Backstepping:
    """The backstepping law of ``shape`` (a ShapeReduction) on ``reduction``'s controller.

    ``reduction`` is the task reduction of the kinematic spec (virtual inputs not held
    nominal are its inputs); ``values`` are exact parameter values (for the equilibria).
    """
    model = shape.model
    ctl = reduction.controller
    base = reduction.base
    r = base.coordinates
    names = list(shape.virtual_twists)
    nu = tuple(sp.Symbol(n, real=True) for n in names)
    zero = sp.ImmutableMatrix.zeros(model.group.tangent_dim, 1)
    reduced = reduce_fields(base, model.group, zero,
                            {n: sp.ImmutableMatrix(t) for n, t in shape.virtual_twists.items()})
    F = sp.Matrix.hstack(*[sp.Matrix(reduced.inputs[n]) for n in names])
    law = {n: (model.nominal[n] if n in model.nominal else ctl.inputs[n]) for n in names}
    phi_kin = sp.Matrix([law[n] for n in names])
    phi_B = ctl.lyapunov
    grad = sp.Matrix([phi_B]).jacobian(list(r))
    k_b = model.gain
    z = sp.Matrix(nu) - phi_kin
    r_dot = F * sp.Matrix(nu)
    u = phi_kin.jacobian(list(r)) * r_dot - (grad * F).T - k_b * z
    u = sp.Matrix([base.simplify(e) for e in u])
    V = phi_B + (z.T * z)[0] / 2
    V_dot = (grad * r_dot)[0] + (z.T * (u - phi_kin.jacobian(list(r)) * r_dot))[0]
    expected = ctl.lyapunov_rate - k_b * (z.T * z)[0]
    certified = bool(ctl.certified) and base.vanishes(V_dot - expected)
    rate = expected if certified else base.simplify(V_dot)
    sigma_dot = sp.Matrix(model.shape_velocity)
    on_shape = dict(zip(nu, shape.input_map * sigma_dot))
    tau = shape.torque([e.xreplace(on_shape) for e in u])
    equilibria = tuple(_equilibria(ctl, base, r_dot, u, phi_kin, nu, values))
    argument = (f"V = phi_B + |nu - phi_kin|^2/2 = {V} >= 0, zero exactly on the task with "
                f"nu = phi_kin. Along the closed loop dV/dt = {rate}"
                + (" <= 0 (proven on B x R^m). " if certified else ". ")
                + "dV/dt = 0 forces nu = phi_kin and the kinematic rate to vanish, so the "
                  "largest invariant set is the kinematic controller's, lifted with "
                  "nu = phi_kin(r): " + "; ".join(
                      f"r = ({', '.join(f'{x:.6g}' for x in e['point'])}) {e['stability']}"
                      for e in equilibria)
                + ". By LaSalle's invariance principle every trajectory in a bounded sublevel "
                  "set of V converges to these points; only the stable ones attract an open set.")
    return Backstepping(k_b, nu, {n: tuple(reduced.inputs[n]) for n in names}, law,
                        tuple(u), tuple(tau), V, rate, certified, equilibria,
                        argument)


def _equilibria(ctl, base, r_dot, u, phi_kin, nu, values):
    """The kinematic equilibria lifted to (r, nu), classified on T B x R^m."""
    r = list(base.coordinates)
    Jac = sp.Matrix.vstack(r_dot, u).jacobian(r + list(nu))     # the closed loop in (r, nu)
    out = []
    for e in ctl.equilibria:
        at = {**values, **dict(zip(r, e.exact))}
        nu_star = [sp.nsimplify(x.xreplace(at)) for x in phi_kin]
        at.update(dict(zip(nu, nu_star)))
        J = np.array(Jac.xreplace(at).evalf(), dtype=float)
        if base.constraints:
            grads = np.array(sp.Matrix(base.constraints).jacobian(r).xreplace(at).evalf(),
                             dtype=float)
            T_B = null_columns(grads, len(r))
        else:
            T_B = np.eye(len(r))
        T = np.block([[T_B, np.zeros((len(r), len(nu)))],
                      [np.zeros((len(nu), T_B.shape[1])), np.eye(len(nu))]])
        eig = np.linalg.eigvals(np.linalg.pinv(T) @ J @ T)
        re = np.real(eig)
        if np.all(re < -STABILITY_TOL):
            kind = "stable"
        elif np.any(re > STABILITY_TOL):
            kind = "saddle" if np.any(re < -STABILITY_TOL) else "unstable"
        else:
            kind = e.stability            # not hyperbolic: the kinematic argument decides
        out.append({"point": [float(x) for x in e.point], "nu": [float(x) for x in nu_star],
                    "stability": kind,
                    "eigenvalues": [[float(np.real(v)), float(np.imag(v))] for v in eig]})
    return out
