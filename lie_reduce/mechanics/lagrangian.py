"""Lagrangian reduction of a principally kinematic system (thesis 5.5.1), done symbolically.

With as many independent nonholonomic constraints as dim G, the constraints
``W_xi(sigma) xi + W_sigma(sigma) sigma_dot = 0`` fix the body velocity: the reconstruction
(5.21) is ``xi = g^-1 dg/dt = -A(sigma) sigma_dot`` with the connection
``A = W_xi^-1 W_sigma``, and no generalized momenta are left. The shape equations come from
the Lagrange-d'Alembert principle with the left-trivialised variations
``delta xi = d eta/dt + ad_xi eta``, restricted to the constrained variations
``eta = -A delta sigma``:

    d/dt dl/dsigma_dot - dl/dsigma - A^T (d mu/dt - ad_xi^* mu) = tau,   mu = dl/dxi,

everything evaluated on the constraints. This is linear in sigma'': ``M(sigma) sigma'' +
h(sigma, sigma_dot) = tau`` (5.19 without momenta; (5.25) for the differential drive, where
h = 0). The change of inputs (5.27): the image of -A(sigma) must be a fixed subspace of the
algebra, spanned by constant twists X (the reduced row echelon basis, so each virtual input is
the body velocity component at its pivot); then ``xi = X nu`` with ``nu = Bm(sigma) sigma_dot``
and ``u = d nu/dt = Bm M^-1 (tau - h) + dBm/dt sigma_dot``.

Example
-------
>>> import lie_reduce
>>> from lie_reduce.mechanics.model import read_model
>>> shape = lagrangian_reduction(read_model(lie_reduce.load_spec("derivations/diffdrive_circle.yaml")))
>>> shape.reconstruction
(rho_w*sigma1_dot/2 + rho_w*sigma2_dot/2, 0, rho_w*sigma1_dot/(2*w) - rho_w*sigma2_dot/(2*w))
>>> list(shape.virtual_inputs)
['vx', 'omega']
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import sympy as sp

from lie_reduce.mechanics.model import MechanicalModel


@dataclass(frozen=True)
class ShapeReduction:
    """The reduced mechanical system: reconstruction, shape dynamics and change of inputs."""

    model: MechanicalModel
    connection: sp.Matrix          # A(sigma): xi = -A sigma_dot
    reconstruction: tuple          # xi = -A(sigma) sigma_dot, entries in sigma, sigma_dot
    mass_matrix: sp.Matrix         # M(sigma)
    bias: tuple                    # h(sigma, sigma_dot): M sigma'' + h = tau
    virtual_twists: dict           # virtual input name -> constant twist X_i (tuple)
    input_map: sp.Matrix           # Bm(sigma): nu = Bm sigma_dot
    backstepping: object = None    # filled in after the task reduction

    @property
    def virtual_inputs(self) -> dict:
        """Virtual input name -> its expression nu_i(sigma, sigma_dot)."""
        nu = self.input_map * sp.Matrix(self.model.shape_velocity)
        return {n: sp.factor(e) for n, e in zip(self.virtual_twists, nu)}

    def input_rate_terms(self) -> sp.Matrix:
        """dBm/dt sigma_dot, the part of d nu/dt that is not Bm sigma''."""
        sigma, sdot = self.model.shape, sp.Matrix(self.model.shape_velocity)
        dB = sp.zeros(*self.input_map.shape)
        for s, v in zip(sigma, sdot):
            dB += sp.diff(self.input_map, s) * v
        return sp.expand(dB * sdot)

    def torque(self, u) -> sp.Matrix:
        """tau realising d nu/dt = u (the inverse of the change of inputs (5.27))."""
        u = sp.Matrix(list(u))
        rhs = self.input_map.LUsolve(u - self.input_rate_terms())
        return (self.mass_matrix * rhs + sp.Matrix(self.bias)).applyfunc(sp.expand)

    def text_lines(self) -> list:
        """The mechanical part of ``reduce``'s text output."""
        m = self.model
        out = [f"shape  {', '.join(map(str, m.shape))} (Lagrangian reduction, principally "
               f"kinematic: {len(m.constraints)} constraints = dim G)",
               "  reconstruction  g^-1 dg/dt = -A(sigma) sigma_dot: "
               + ", ".join(f"{b} = {e}" for b, e in zip(m.body_velocity, self.reconstruction)),
               f"  mass matrix  M(sigma) = {self.mass_matrix.tolist()}",
               f"  shape dynamics  M sigma'' + h = ({', '.join(m.torques)}), h = "
               f"{list(self.bias)}",
               "  change of inputs  " + ", ".join(f"{n} = {e}" for n, e in
                                                  self.virtual_inputs.items())
               + f"; u = d nu/dt = Bm M^-1 (tau - h) + dBm/dt sigma_dot, Bm = "
                 f"{self.input_map.tolist()}"]
        bs = self.backstepping
        if bs is not None:
            out.append("  backstepping  kinematic law " + ", ".join(
                f"{n} = {e}" for n, e in bs.kinematic_law.items()))
            for name, e in zip(bs.nu, bs.virtual_rate):
                out.append(f"    d{name}/dt = {e}")
            for name, e in zip(m.torques, bs.torque):
                out.append(f"    {name} = {e}")
            out.append(f"    V = {bs.lyapunov}")
            out.append(f"    dV/dt = {bs.lyapunov_rate}"
                       + ("  <= 0, proven" if bs.certified else ""))
            out.append(f"    LaSalle: {bs.argument}")
        return out

    def to_json(self) -> dict:
        m = self.model
        out = {"coordinates": [str(s) for s in m.shape],
               "velocities": [str(s) for s in m.shape_velocity],
               "torques": list(m.torques),
               "mass_matrix": [[str(e) for e in row] for row in self.mass_matrix.tolist()],
               "bias": [str(e) for e in self.bias],
               "connection": [[str(e) for e in row] for row in self.connection.tolist()],
               "reconstruction": {"body_velocity": [str(b) for b in m.body_velocity],
                                  "twist": [str(e) for e in self.reconstruction]},
               "change_of_inputs": {
                   "virtual_inputs": {n: str(e) for n, e in self.virtual_inputs.items()},
                   "twists": {n: [str(e) for e in t] for n, t in self.virtual_twists.items()},
                   "input_map": [[str(e) for e in row] for row in self.input_map.tolist()],
                   "nominal": {n: str(v) for n, v in m.nominal.items()}}}
        out["backstepping"] = self.backstepping.to_json() if self.backstepping else None
        return out


def _short(expr):
    """A short exact form of a rational expression: expanded terms over a common denominator,
    or its factorisation where that is shorter (sympy's simplify is far slower here)."""
    out = sp.cancel(sp.expand(expr))
    factored = sp.factor(out)
    return factored if sp.count_ops(factored) < sp.count_ops(out) else out


def _linear_part(exprs, symbols, model, what):
    """The matrix W with exprs = W symbols, checked to be exact and free of the symbols."""
    W = sp.Matrix(exprs).jacobian(list(symbols))
    if any(sp.diff(W, s) != sp.zeros(*W.shape) for s in symbols) or \
            sp.expand(sp.Matrix(exprs) - W * sp.Matrix(list(symbols))) != sp.zeros(len(exprs), 1):
        raise model.error(f"the {what} must be linear and homogeneous in the velocities "
                          f"(body velocity and shape velocities)", "constraints")
    return W


def lagrangian_reduction(model: MechanicalModel) -> ShapeReduction:
    """Reconstruction, shape dynamics and change of inputs of a principally kinematic system.

    Raises SpecError when the constraints are not linear in the velocities, are not
    ``dim G`` independent constraints on the body velocity (the system is then not principally
    kinematic and would keep generalized momenta), or when the velocities they allow do not
    span a fixed subspace of the algebra with one direction per shape coordinate.
    """
    group = model.group
    xi, sdot = model.body_velocity, model.shape_velocity
    n = len(xi)
    velocities = (*xi, *sdot)
    W = _linear_part(model.constraints, velocities, model, "constraints")
    W_xi, W_s = W[:, :n], W[:, n:]
    if len(model.constraints) != n or sp.cancel(W_xi.det()) == 0:
        raise model.error(
            f"not principally kinematic: the reduction needs {n} (= dim {group.name}) "
            f"independent constraints that fix the body velocity from the shape velocities, "
            f"got {len(model.constraints)} of rank {W_xi.rank(simplify=True)} in the body "
            f"velocity (generalized momenta are not handled)", "constraints")
    A = W_xi.LUsolve(W_s).applyfunc(_short)
    rec = sp.expand(-A * sp.Matrix(sdot))
    on_constraint = dict(zip(xi, rec))
    check = sp.Matrix(model.constraints).xreplace(on_constraint).applyfunc(sp.cancel)
    if check != sp.zeros(n, 1):          # cannot happen for a correct solve; cheap to prove
        raise RuntimeError(f"the reconstruction does not satisfy the constraints: {check}")
    M, h = _shape_dynamics(model, A, rec)
    X, Bm = _change_of_inputs(model, A)
    return ShapeReduction(model, A, tuple(rec), M, h, X, Bm)


def _time_derivative(expr, sigma, sdot, sddot):
    return sum(sp.diff(expr, s) * v + sp.diff(expr, v) * a
               for s, v, a in zip(sigma, sdot, sddot))


def _shape_dynamics(model, A, rec):
    """M(sigma) and h(sigma, sigma_dot) of the Lagrange-d'Alembert shape equations."""
    group = model.group
    xi, sigma, sdot = model.body_velocity, model.shape, model.shape_velocity
    sddot = tuple(sp.Symbol(f"{s}_ddot", real=True) for s in sigma)
    on = dict(zip(xi, rec))
    l = model.kinetic_energy
    mu = sp.Matrix([sp.diff(l, x).xreplace(on) for x in xi])
    p_sigma = [sp.diff(l, v).xreplace(on) for v in sdot]
    f_sigma = [sp.diff(l, s).xreplace(on) for s in sigma]
    ad = sp.Matrix(group.ad(sp.Matrix(rec)))
    mu_dot = sp.Matrix([_time_derivative(e, sigma, sdot, sddot) for e in mu])
    momentum_balance = mu_dot - ad.T * mu            # zero for a free body (Euler-Poincare)
    E = sp.Matrix([_time_derivative(p_sigma[a], sigma, sdot, sddot) - f_sigma[a]
                   for a in range(len(sigma))]) - A.T * momentum_balance
    E = sp.expand(E)
    M = E.jacobian(list(sddot)).applyfunc(_short)
    h = E.xreplace({a: 0 for a in sddot}).applyfunc(_short)
    if (M - M.T).applyfunc(sp.cancel) != sp.zeros(*M.shape):
        raise RuntimeError(f"the reduced mass matrix is not symmetric: {M}")
    values = model.spec.parameter_values()
    at = {**values, **{s: 0.3 * (i + 1) for i, s in enumerate(sigma)}}
    eig = np.linalg.eigvalsh(np.array(M.xreplace(at).evalf(), dtype=float))
    if eig.min() <= 0:
        raise model.error(f"the reduced mass matrix M(sigma) = {M.tolist()} is not positive "
                          f"definite at the parameter values (eigenvalues {eig}); check the "
                          f"kinetic energy", "kinetic_energy")
    return M, tuple(h)


def _change_of_inputs(model, A):
    """Constant twists X (reduced row echelon basis of the image of -A) and Bm(sigma)."""
    body, sigma = model.body_velocity, model.shape
    rows = (-A).T.applyfunc(sp.cancel)                 # row a: the twist of sigma_a_dot
    echelon, pivots = rows.rref(iszerofunc=lambda e: sp.cancel(e) == 0, simplify=sp.cancel)
    X = [echelon.row(i) for i in range(len(pivots))]
    if any(x.has(*sigma) for x in X):
        raise model.error("the allowed body velocities -A(sigma) span a subspace that turns "
                          "with the shape: the task reduction needs constant twists",
                          "constraints")
    if len(pivots) != len(sigma):
        raise model.error(f"the {len(sigma)} shape velocities move the body in only "
                          f"{len(pivots)} independent directions; the change of inputs needs "
                          f"one direction per shape coordinate", "constraints")
    Bm = (-A)[list(pivots), :].applyfunc(_short)
    Xm = sp.Matrix.vstack(*X).T
    if (Xm * Bm + A).applyfunc(sp.cancel) != sp.zeros(*A.shape):
        raise RuntimeError("the change of inputs does not reproduce the reconstruction")
    names = [str(body[j]) for j in pivots]
    return {nm: tuple(x) for nm, x in zip(names, X)}, Bm
