"""How the post-impact correction (control.correction, control.blend; copwalk.core.correction) is
reported: the same words in every command's text and JSON, and nothing at the default ("none"), so
every existing output stays as it was."""

from __future__ import annotations

import math

import numpy as np
import yaml
from scipy.integrate import solve_ivp

from copwalk.config import Config
from copwalk.core import closed_loop as cl
from copwalk.core import correction as co
from copwalk.core.laws import NATURAL


def correction_of(source: "Config | str") -> tuple[str, float]:
    """(control.correction, control.blend) of a Config or of a result's stored config YAML (whose
    canonical form leaves both out at their defaults)."""
    if isinstance(source, Config):
        return source.control.correction, float(source.control.blend)
    control = (yaml.safe_load(source) or {}).get("control") or {} if source else {}
    return str(control.get("correction", "none")), float(control.get("blend", 0.5))


def correction_summary(source: "Config | str") -> dict:
    """{"correction": kind, "blend": s_c} for the JSON summaries; {} without a correction."""
    kind, blend = correction_of(source)
    return {} if kind == "none" else {"correction": kind, "blend": blend}


def correction_text(source: "Config | str") -> str | None:
    """One line for the text outputs; None without a correction."""
    kind, blend = correction_of(source)
    if kind == "none":
        return None
    return (f"{kind}: after each impact the reference is q^d + q_c, through the post-impact state and its "
            f"velocity at s = 0, back on q^d with two derivatives at s_c = {blend:g}")


def section_problem(cfg: Config) -> str | None:
    """Why the MFPT chain cannot take this config's correction (None if it can): its states are on the
    nominal path at the mid-step section only if the correction has blended out by then."""
    kind, blend = correction_of(cfg)
    if kind != "none" and blend > cfg.mfpt.section:
        return (f"control.blend = {blend:g} is beyond mfpt.section = {cfg.mfpt.section:g}: the chain's states at the "
                f"section would be off the nominal path (the correction has not blended out); use control.blend <= "
                f"mfpt.section")
    return None


def tracking_errors(sim, problem, corrected):
    """Per step: the tracking error q - q^d - q_c and its rate dq - (q^d' + q_c') sdot, at the start and
    their largest over the step, from the recorded series (q_c from the step's initial state)."""
    q0, d1, _ = problem.reference.point(0.0)
    sc = problem.config.control.blend
    out = []
    for k in range(1, sim.steps_completed + 1):
        m = sim.step == k
        q, dq, s, sd = sim.q[m], sim.dq[m], sim.s[m], sim.ds[m]
        b = co.coefficients(q[0], dq[0], sd[0], q0, d1, sc) if corrected else np.zeros((5, co.N_BERN))
        e = np.empty(len(s))
        de = np.empty(len(s))
        for i in range(len(s)):
            r, r1, *_ = co.evaluate(b, sc, s[i])
            qd, qd1, _ = problem.reference.point(s[i])
            e[i] = np.max(np.abs(q[i] - qd - r))
            de[i] = np.max(np.abs(dq[i] - (qd1 + r1) * sd[i]))
        out.append((e[0], de[0], e.max(), de.max()))
    return np.array(out)


def corrected_zero_dynamics(problem, b, sd0, s_end):
    """sdot at s_end of the 1-DoF zero dynamics on the corrected path q^d + q_c, by solve_ivp in s on
    zeta = sdot^2 / 2 (sddot from the closed loop at the state on the corrected path, where psi = 0)."""
    ctrl = problem.ctrl.copy()
    ctrl[cl.K_CORR + co.C_B: cl.K_CORR + co.C_B + co.N_B] = b.ravel()
    sc = problem.config.control.blend

    def rhs(s, zeta):
        sd = math.sqrt(2.0 * zeta[0])
        qd, qd1, _ = problem.reference.point(s)
        r, r1, *_ = co.evaluate(b, sc, s)
        x = np.zeros(cl.N_X)
        x[cl.X_Q:cl.X_Q + 5] = qd + r
        x[cl.X_DQ:cl.X_DQ + 5] = (qd1 + r1) * sd
        x[cl.X_S] = s
        x[cl.X_SD] = sd
        _, aux, code = cl.closed_loop(x, problem.pc, problem.pp, problem.reference.coeffs, problem.cop,
                                      problem.closed_loop_lp, ctrl, NATURAL)
        return [aux[cl.A_SDD]]

    sol = solve_ivp(rhs, (0.0, s_end), [0.5 * sd0 * sd0], method="DOP853", rtol=1e-12, atol=1e-12)
    return math.sqrt(2.0 * sol.y[0, -1])
