"""The monodromy of one full-order step with toe roll, with the contact-mode switches inside it.

Along the SciPy-driven solution of copwalk.analysis.toe_contact (the same modes, the same guards),
the state-transition matrix Phi is integrated beside the state, dPhi/dt = J(x) Phi, in each mode,
every J exact:

* ``flat`` (13 states): copwalk.core.closed_loop_jacobian (the W row zero: nothing reads W);
* ``late`` (13): the flat plant under the pivot law, copwalk.core.toe_jacobian.pivot_jacobian(late=1);
* ``pivot`` (15): the pivot law, copwalk.core.toe_jacobian.pivot_jacobian (complex step through the
  field, the finite-time terms' derivative exact);

and at each located switch the saltation matrix of a change of vector field at a guard g,

    S = Pi + (f+(Pi x) - Pi f-(x)) grad g^T / (grad g . f-(x)),

Pi the embedding of the flat state in the pivoting one (two zeros appended; the identity flat ->
late). The guards: the controller's switch s = s_r, g = s_r - s (flat -> pivot, ``at_s_r``, or flat ->
late); the plant's CoP reaching the toe, g = (l_max + tol - l) R_z of the flat plant (flat -> pivot,
``early``; late -> pivot, ``late``), its gradient a complex step of the CoP's formula (eq. 11) on q, dq
and the mode's exact ddq (copwalk.core.toe_jacobian.cop_guard_gradient). After an early start the
pivot law's field jumps at s = s_r while pivoting (q_f^d'' does: the profile's knot; no mode changes,
and the simulator integrates across it): the same saltation with g = s_r - s, f- the field just below
s_r, Pi the identity. At the landing, the impact's
Jacobian D Delta (copwalk.core.toe_impact, complex step) times the impact's saltation
I - f- grad g^T / (grad g . f-), g the swing sole's height above the landing (complex step,
toe_jacobian.swing_height_gradient). The section is the one of copwalk.analysis.floquet: z = (q, dq)
just after the impact, sdot the projection of dq on q'(0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from copwalk.analysis.floquet import (ATOL, CHECK_FACTOR, FD_STEP, METHODS, NEWTON_MAXITER, NEWTON_TOL, RTOL,
                                      FloquetResult, _num, newton_cycle, sorted_eig, two_decade_change)
from copwalk.analysis.toe_contact import FLAT_FAILURES, PIVOT_FAILURES, _flat_plant_pivot_law, simulate_toe
from copwalk.core import closed_loop as cl
from copwalk.core import toe_loop as tl
from copwalk.core.biped import P_LMAX, P_TOE_START
from copwalk.core.cl_laws import tag_of
from copwalk.core.closed_loop_jacobian import _closed_loop_jacobian
from copwalk.core.laws import MODE_NATURAL
from copwalk.core.toe_impact import FOOT_RATE_KEPT, toe_impact
from copwalk.core.toe_jacobian import CS_H, cop_guard_gradient, pivot_jacobian, swing_height_gradient
from copwalk.config import to_yaml
from copwalk.outcomes import NoCycleError, Outcome
from copwalk.problem import Problem

N_Z = 10
# the flat state in the pivoting one (q_f = dq_f = 0 appended)
EMBED = np.eye(tl.N_XT, cl.N_X)


class _Loop:
    """The three modes' fields, Jacobians and guards on one problem."""

    def __init__(self, problem: Problem, ctrl):
        self.p = problem
        self.ctrl = ctrl
        self.args = (problem.pc, problem.pp, problem.reference.coeffs)
        self.lever = problem.pp[P_LMAX] + ctrl[cl.K_COP_TOL]
        self.tag = tag_of(problem.lp)  # once: numba's typing of the tag costs as much as the kernel

    def flat(self, x):
        pc, pp, co = self.args
        return cl._closed_loop(x, pc, pp, co, self.p.cop, self.p.lp, self.ctrl, MODE_NATURAL, self.tag)

    def flat_f(self, x):
        return self.flat(x)[0]

    def flat_g(self, x):
        return cl.guards(x, self.flat(x)[1], self.ctrl)

    def flat_j(self, x):
        pc, pp, co = self.args
        jac, _, _ = _closed_loop_jacobian(x, pc, pp, co, self.p.cop, self.p.lp, self.ctrl, MODE_NATURAL, self.tag)
        J = np.zeros((cl.N_X, cl.N_X))
        for i in range(5):
            J[cl.X_Q + i, cl.X_DQ + i] = 1.0
        J[cl.X_DQ:cl.X_DQ + 5, :12] = jac[:5]
        J[cl.X_S, cl.X_SD] = 1.0
        J[cl.X_SD, :12] = jac[5]
        return J

    def late_f(self, x):
        return _flat_plant_pivot_law(self.p, x, self.ctrl)[0]

    def late_g(self, x):
        return _flat_plant_pivot_law(self.p, x, self.ctrl)[1]

    def late_j(self, x):
        return pivot_jacobian(x, *self.args, self.ctrl, 1)[0]

    def pivot(self, x):
        return tl.pivot_closed_loop(x, *self.args, self.ctrl)

    def pivot_f(self, x):
        return self.pivot(x)[0]

    def pivot_g(self, x):
        g = np.empty(cl.N_EV)
        tl.pivot_guards_into(x, self.pivot(x)[1], self.ctrl, g)
        return g

    def pivot_j(self, x):
        return pivot_jacobian(x, *self.args, self.ctrl, 0)[0]

    def cop_grad(self, x, f, J):
        """grad (N_X) of the flat plant's CoP guard at the toe, (l_max + tol - l) R_z, in the flat or the
        late mode (its field f and Jacobian J give ddq and its gradient)."""
        return cop_guard_gradient(self.p.pp, x, f[cl.X_DQ:cl.X_DQ + 5].copy(),
                                  np.ascontiguousarray(J[cl.X_DQ:cl.X_DQ + 5]), self.lever)[0]


def _segment(f, jac, guard, events, t, x, phi, t_max, rtol, atol):
    """Integrate (x, Phi) until the first of ``events`` ({name: (index or callable, direction)})."""
    n, k = len(x), phi.shape[1]

    def rhs(_, y):
        xx = y[:n]
        return np.concatenate([f(xx), (jac(xx) @ y[n:].reshape(n, k)).ravel()])

    fns, names = [], []
    for name, (which, direction) in events.items():
        fn = (lambda tt, y, c=which: c(y[:n])) if callable(which) else (lambda tt, y, i=which: guard(y[:n])[i])
        fn.terminal, fn.direction = True, direction
        fns.append(fn)
        names.append(name)
    sol = solve_ivp(rhs, (t, t_max), np.concatenate([x, phi.ravel()]), method="DOP853", rtol=rtol, atol=atol,
                    events=fns)
    hit = [(te[0], i) for i, te in enumerate(sol.t_events) if len(te)]
    if not hit:
        raise ValueError(f"the step ended without an event ({sol.message})")
    t_ev, i = min(hit)
    y = sol.y_events[i][0]
    return names[i], t_ev, y[:n].copy(), y[n:].reshape(n, k).copy()


def switch_saltation(f_minus, f_plus, x_minus, x_plus, grad_g, embed):
    """S (n+ x n-) of a change of vector field at the guard g (module docstring)."""
    fm = f_minus(x_minus)
    return embed + np.outer(f_plus(x_plus) - embed @ fm, grad_g) / float(grad_g @ fm)


def impact_section(problem: Problem, x, pp=None):
    """z = (q, dq) (10) just after the toe landing from the pivoting state x (N_XT); real or complex
    (``pp`` the plant's parameters in x's dtype)."""
    Q = np.concatenate([[x[tl.X_QF]], x[:5]])
    dQ = np.concatenate([[x[tl.X_DQF]], x[5:10]])
    Q[5] -= Q[0]
    dQ[5] -= dQ[0]
    q_new, dq_new, *_ = toe_impact(problem.pp if pp is None else pp, Q, dQ, FOOT_RATE_KEPT)
    return np.concatenate([q_new, dq_new])


def impact_jacobian(problem: Problem, x):
    """d z+ / d x (10, N_XT) of the toe landing, by complex step (the map is algebraic)."""
    ppz = problem.pp.astype(np.complex128)
    D = np.zeros((N_Z, tl.N_XT))
    for j in list(range(10)) + [tl.X_QF, tl.X_DQF]:
        xc = x.astype(np.complex128)
        xc[j] += 1j * CS_H
        D[:, j] = impact_section(problem, xc, ppz).imag / CS_H
    return D


def toe_monodromy(problem: Problem, z, rtol: float = 1e-12, atol: float = 1e-12, saltation: bool = True,
                  ctrl=None):
    """(P(z) (10,), DP(z) (10, 10), info) for one step from the section state z = (q, dq), with the
    closed loop's ``ctrl`` (default the problem's; e.g. a plant's ankle-torque offset).

    ``info``: start_mode (at_s_r, early, late, none), rotation_s, rotation_t, sdot_end, duration.
    ``saltation=False`` leaves the rotation's saltation out (a check that it matters; not a result)."""
    loop = _Loop(problem, problem.ctrl.copy() if ctrl is None else np.array(ctrl, dtype=float))
    z = np.asarray(z, dtype=float)
    x = problem.state(z[:5], z[5:10], 0.0)
    E = np.zeros((cl.N_X, N_Z))
    E[:10, :10] = np.eye(10)
    d1 = np.real(problem.reference.coeffs[:, 1])
    E[cl.X_SD, 5:10] = d1 / (d1 @ d1)
    phi = E
    s_r = float(problem.pc[P_TOE_START])
    t_max = problem.config.sim.max_time
    info = {"start_mode": "none", "rotation_s": float("nan"), "rotation_t": float("nan")}
    mode, t = "flat", 0.0
    armed = loop.flat_g(x)[cl.E_IMPACT] > 0.0
    modes = {"flat": (loop.flat_f, loop.flat_j, loop.flat_g, FLAT_FAILURES),
             "late": (loop.late_f, loop.late_j, loop.late_g, FLAT_FAILURES),
             "pivot": (loop.pivot_f, loop.pivot_j, loop.pivot_g, PIVOT_FAILURES)}
    while True:
        f, jac, guard, fails = modes[mode]
        events = {name: (i, -1) for i, name in fails.items()}
        events["impact" if armed else "lift"] = (cl.E_IMPACT, -1 if armed else 1)
        if mode != "pivot":
            events["toe"] = (cl.E_TOE, -1)
        if mode == "flat":
            events["s_r"] = (lambda xx: s_r - xx[cl.X_S], -1)
        if mode == "pivot" and x[cl.X_S] < s_r:  # an early rotation: the pivot law's q_f^d'' jumps at s_r
            events["knot"] = (lambda xx: s_r - xx[cl.X_S], -1)
        name, t, x, phi = _segment(f, jac, guard, events, t, x, phi, t_max, rtol, atol)
        if name == "lift":
            armed = True
            continue
        if name == "s_r":  # the controller's switch: flat -> pivot (at_s_r) or flat -> late
            x[cl.X_S] = max(x[cl.X_S], s_r)
            late = _flat_plant_pivot_law(problem, x, loop.ctrl)[2] <= problem.pp[P_LMAX] + loop.ctrl[cl.K_COP_TOL]
            grad = np.zeros(cl.N_X)
            grad[cl.X_S] = -1.0
            embed = np.eye(cl.N_X) if late else EMBED
            f_plus = loop.late_f if late else loop.pivot_f
            xp = embed @ x
            S = switch_saltation(loop.flat_f, f_plus, x, xp, grad, embed) if saltation else embed
            phi, x = S @ phi, xp
            if late:
                mode = "late"
                continue
            info.update(start_mode="at_s_r", rotation_s=float(x[cl.X_S]), rotation_t=float(t))
            mode = "pivot"
            continue
        if name == "knot":  # the field's jump at s = s_r (f- the limit from below), g = s_r - s
            x[cl.X_S] = max(x[cl.X_S], s_r)
            x_below = x.copy()
            x_below[cl.X_S] = np.nextafter(s_r, -np.inf)
            grad = np.zeros(tl.N_XT)
            grad[cl.X_S] = -1.0
            if saltation:
                phi = switch_saltation(loop.pivot_f, loop.pivot_f, x_below, x, grad, np.eye(tl.N_XT)) @ phi
            continue
        if name == "toe":  # the plant's CoP at the toe: it pivots (early from flat, late from late)
            fm = f(x)
            grad = loop.cop_grad(x, fm, jac(x))
            xp = EMBED @ x
            S = switch_saltation(f, loop.pivot_f, x, xp, grad, EMBED) if saltation else EMBED
            phi, x = S @ phi, xp
            info.update(start_mode="early" if mode == "flat" else "late", rotation_s=float(x[cl.X_S]),
                        rotation_t=float(t))
            mode = "pivot"
            continue
        if name != "impact":
            raise ValueError(f"the step ended {name}")
        break
    if mode != "pivot":  # landed flat: the toe landing's map at q_f = dq_f = 0
        fm = EMBED @ f(x)
        x, phi = EMBED @ x, EMBED @ phi
    else:
        fm = f(x)
    grad = swing_height_gradient(problem.pc, x, int(mode == "pivot"))
    S_imp = np.eye(len(x)) - np.outer(fm, grad) / float(grad @ fm)
    D = impact_jacobian(problem, x)
    info.update(sdot_end=float(x[cl.X_SD]), duration=float(t))
    return impact_section(problem, x), D @ S_imp @ phi, info


# ---------------------------------------------------------------------------------------------------
# the full-order cycle with toe roll and its multipliers (copwalk.analysis.full_order routes here)


@dataclass(frozen=True)
class ToeFloquetResult(FloquetResult):
    """FloquetResult of the toe-roll step, with where the cycle's rotation starts."""

    step_outcome: str = "completed"  # the contact-mode simulator's label of the last step evaluated
    start_mode: str = ""  # at_s_r / early / late / none (landed flat)
    rotation_s: float = math.nan
    rotation_t: float = math.nan

    @property
    def method_text(self) -> str:
        return ({"monodromy": "the monodromy matrix along the contact-mode simulator (exact Jacobians), with the "
                 "saltation of the rotation's start and the toe landing's",
                 "fd": "central differences of the contact-mode simulator"}[self.method])

    @property
    def check_text(self) -> str:
        return {"monodromy": "10x looser integrator tolerances", "fd": "halving the difference step"}[self.method]

    @property
    def rotation_text(self) -> str:
        if self.start_mode == "none":
            return "the cycle's step lands with the foot flat (no rotation)"
        if not self.start_mode:
            return f"not available ({self.step_outcome})"
        return (f"the cycle's foot starts turning about its toe at s = {self.rotation_s:.6g}, t = "
                f"{self.rotation_t:.6g} s ({self.start_mode})")

    def summary(self) -> dict:
        out = super().summary()
        out.update(floquet_outcome=self.step_outcome, floquet_rotation_start=self.start_mode,
                   floquet_rotation_s=_num(self.rotation_s), floquet_rotation_t=_num(self.rotation_t),
                   floquet_simulator="toe_contact (scipy)")
        return out


def _fd_map(problem: Problem, z, rtol, atol, ctrl=None):
    """(label, P(z), info) by the contact-mode simulator (copwalk.analysis.toe_contact)."""
    r = simulate_toe(problem, steps=1, x0=problem.state(z[:5], z[5:10], 0.0), ctrl=None if ctrl is None else ctrl.copy(),
                     rtol=rtol, atol=atol)
    if r["outcome"] != "completed":
        return r["outcome"], None, {}
    info = {"start_mode": r["start_mode"][0], "rotation_s": float(r["rotation_s"][0]),
            "rotation_t": float(r["rotation_t"][0]), "sdot_end": float(r["sdot_end"][0]), "duration": float(r["t"])}
    return "completed", r["x_end"][:N_Z].copy(), info


def _fd_jacobian(problem: Problem, z, step, rtol, atol, ctrl=None):
    J = np.empty((N_Z, N_Z))
    for j in range(N_Z):
        h = step * max(1.0, abs(z[j]))
        ends = []
        for sign in (1.0, -1.0):
            zz = z.copy()
            zz[j] += sign * h
            label, pz, _ = _fd_map(problem, zz, rtol, atol, ctrl)
            if pz is None:
                return None, label
            ends.append(pz)
        J[:, j] = (ends[0] - ends[1]) / (2.0 * h)
    return J, "completed"


def toe_floquet(problem: Problem, method: str = "monodromy", fd_step: float = FD_STEP, rtol: float = RTOL,
                atol: float = ATOL, tol: float = NEWTON_TOL, max_iter: int = NEWTON_MAXITER,
                ctrl=None) -> ToeFloquetResult:
    """Newton on z = P(z) from the reduced cycle, then the multipliers of DP at the fixed point, for a
    toe-roll gait: ``monodromy`` (toe_monodromy: the reported DP at rtol, the checks 10x and 100x looser,
    the accuracy estimate as copwalk.analysis.floquet's) or ``fd`` (central differences of the
    contact-mode simulator, checked at half the step); ``ctrl`` the closed loop's (default the
    problem's; e.g. a plant's ankle-torque offset)."""
    if method not in METHODS:
        raise ValueError(f"method {method!r}: expected one of {', '.join(METHODS)}")
    from copwalk.analysis.toe_run import check_supported

    check_supported(problem)
    fixed_point, slope = problem.cycle.fixed_point, problem.cycle.slope
    if not math.isfinite(fixed_point):
        raise NoCycleError("the reduced return map has no fixed point to start Newton from")
    q0, d1, _ = problem.reference.point(0.0)
    z = np.concatenate([q0, d1 * fixed_point / problem.alpha])

    def evaluate(zz, r, a):
        try:
            if method == "monodromy":
                pz, J, info = toe_monodromy(problem, zz, r, a, ctrl=ctrl)
                return "completed", pz, J, info
            label, pz, info = _fd_map(problem, zz, r, a, ctrl)
            if pz is None:
                return label, None, None, {}
            J, label = _fd_jacobian(problem, zz, fd_step, r, a, ctrl)
            return label, pz, J, info
        except ValueError as exc:  # an uncovered contact sequence or a failed step of the tangent run
            return f"not covered: {exc}", None, None, {}

    last = {}

    def step(zz):
        label, pz, J, info = evaluate(zz, rtol, atol)
        last.update(J=J, info=info)
        return label, pz, lambda: (J, label)

    z, converged, residual, iterations, label = newton_cycle(step, z, tol, max_iter)
    J, info = last["J"], last["info"]
    if converged and J is None:  # P(z) but no DP (a differenced step failed)
        converged = False
    nan10 = np.full(N_Z, np.nan)
    result = dict(
        converged=converged, outcome=Outcome.COMPLETED if label == "completed" else Outcome.ERROR,
        fixed_state=z.copy(), sdot_start=math.nan, sdot_end=math.nan, period=math.nan,
        multipliers=nan10.astype(complex), multipliers_half=nan10.astype(complex), jacobian=np.full((N_Z, N_Z), np.nan),
        jacobian_half=np.full((N_Z, N_Z), np.nan), fd_step=fd_step if method == "fd" else math.nan,
        fd_change=math.nan, dominant_change=math.nan, newton_iterations=iterations, residual=residual,
        reduced_fixed_point=float(fixed_point), reduced_slope=float(slope), law=problem.law.code, rtol=rtol,
        atol=atol, config_yaml=to_yaml(problem.config), method=method, multiplier_error=nan10.copy(),
        step_outcome=label,
    )
    if converged:
        if method == "monodromy":
            Jh = evaluate(z, rtol * CHECK_FACTOR, atol * CHECK_FACTOR)[2]
            Jc = evaluate(z, rtol * CHECK_FACTOR ** 2, atol * CHECK_FACTOR ** 2)[2]
        else:
            Jh, Jc = _fd_jacobian(problem, z, 0.5 * fd_step, rtol, atol, ctrl)[0], None
        if Jh is None:
            result.update(converged=False, step_outcome="the check's run failed")
        else:
            ev, cond = sorted_eig(J)
            evh, _ = sorted_eig(Jh)
            change = two_decade_change(J, Jh, Jc, lambda d: np.linalg.norm(d, 2))
            result.update(
                sdot_start=float(problem.state(z[:5], z[5:10], 0.0)[cl.X_SD]), sdot_end=info["sdot_end"],
                period=info["duration"], multipliers=ev, multipliers_half=evh, jacobian=J, jacobian_half=Jh,
                fd_change=float(np.max(np.abs(J - Jh)) / max(np.max(np.abs(J)), 1e-300)),
                dominant_change=float(abs(ev[0] - evh[0])), multiplier_error=cond * change,
                start_mode=info["start_mode"], rotation_s=info["rotation_s"], rotation_t=info["rotation_t"])
    return ToeFloquetResult(**result)
