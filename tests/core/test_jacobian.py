"""The exact Jacobian of the closed loop (copwalk.core.closed_loop.rhs_jacobian) and of the model terms
(copwalk.core.model_jacobian) against Richardson-extrapolated central differences of the functions they
differentiate (closed_loop, dynamics_terms), at states on and off the path that exercise both the
series and the pow() evaluations of the regularised powers, for law 1 (linear and table CoP profile)
and law 2 in each branch of (31), with and without plant error."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import load_config
from copwalk.core import biped as core
from copwalk.core import closed_loop as cl
from copwalk.core import closed_loop_jacobian as clj
from copwalk.core.cl_laws import tag_of
from copwalk.core import laws
from copwalk.core import model_jacobian as mj
from copwalk.problem import Problem

ROWS = [cl.X_DQ + i for i in range(5)] + [cl.X_SD]  # the rows of dx that rhs_jacobian differentiates
TABLE = ["cop.profile=table", "cop.s=[0, 0.5, 1]", "cop.l=[-0.05, 0.1, 0.15]"]
ERROR = "configs/paper-model-error.yaml"
KNOTS = (0.5,)  # interior knots of the table profile: keep states (and steps) off them
FD_TOL = 1e-7  # relative, entry by entry above the difference's noise floor (see _agreement)
NOISE = 10.0  # round-off of the differenced function, in units of eps (|f| + |df/dx| |x|)


def _problem(path=None, overrides=()):
    return Problem.from_config(load_config(path, list(overrides)))


def _args(problem):
    return problem.pc, problem.pp, problem.reference.coeffs, problem.cop, problem.lp, problem.ctrl


def _tag(problem):
    return tag_of(problem.lp)


def _f(problem, x, mode):
    dx, _, code = cl.closed_loop(x, *_args(problem), mode)
    assert code == 0
    return dx[ROWS]


# ---- states ----------------------------------------------------------------------------------------


def _signed_log_uniform(rng, lo, hi, n):
    return rng.choice([-1.0, 1.0], n) * np.exp(rng.uniform(np.log(lo), np.log(hi), n))


def _states(problem, rng, kind, n):
    """n states near the path: ``kind`` sets the size of q - q^d and dq - q' sdot."""
    out = []
    while len(out) < n:
        s = rng.uniform(0.05, 0.95)
        if min(abs(s - k) for k in KNOTS) < 0.02:
            continue
        sd = rng.uniform(1.5, 3.5)
        q, d1, _ = problem.reference.point(s)
        x = np.zeros(cl.N_X)
        x[:5], x[5:10], x[cl.X_S], x[cl.X_SD] = q, d1 * sd, s, sd
        if kind == "series":  # every e, eps de, phi << delta: the series branch of rhs
            x[:5] += rng.uniform(-3e-6, 3e-6, 5)
            x[5:10] += rng.uniform(-3e-6, 3e-6, 5) / problem.ctrl[cl.K_EPS]
        elif kind == "corner":  # |e|, |eps de| ~ delta: each power on either side of the series' reach
            x[:5] += _signed_log_uniform(rng, 1e-6, 1e-3, 5)
            x[5:10] += _signed_log_uniform(rng, 1e-6, 1e-3, 5) / problem.ctrl[cl.K_EPS]
        elif kind == "pow":  # errors 1e-3 .. 1e-1: pow() throughout
            x[:5] += _signed_log_uniform(rng, 1e-3, 1e-1, 5)
            x[5:10] += _signed_log_uniform(rng, 1e-3, 1e-1, 5)
        elif kind == "mixed":  # some joints on the path (series) while others are not (pow)
            off = rng.random(5) < 0.5
            off[rng.integers(5)] = True
            x[:5] += np.where(off, _signed_log_uniform(rng, 1e-3, 1e-1, 5), 0.0)
            x[5:10] += np.where(off, _signed_log_uniform(rng, 1e-3, 1e-1, 5), 0.0)
        out.append(x)
    return out


# ---- finite differences ------------------------------------------------------------------------------


def _sig_scales(problem, x):
    """The lengths over which the regularised powers of each joint vary: sqrt(e^2 + delta^2),
    sqrt(z^2 + delta^2) and sqrt(phi^2 + delta^2), z = eps de, phi of (19)."""
    ctrl = problem.ctrl
    eps, nu, delta = ctrl[cl.K_EPS], ctrl[cl.K_NU], ctrl[cl.K_DELTA]
    q, d1, _ = problem.reference.point(x[cl.X_S])
    e = x[:5] - q
    z = eps * (x[5:10] - d1 * x[cl.X_SD])
    phi = e + z * (z * z + delta**2) ** (0.5 * (1 - nu)) / (2 - nu)
    return np.minimum(np.hypot(e, delta), np.hypot(phi, delta)), np.minimum(np.hypot(z, delta), np.hypot(phi, delta))


def fd_steps(problem, x, frac=0.05):
    """Per-coordinate steps: ``frac`` of the smallest length over which the coordinate moves a
    regularised power (or the model, scale 1; or the distance to a CoP knot)."""
    eps = problem.ctrl[cl.K_EPS]
    se, sz = _sig_scales(problem, x)
    _, d1, d2 = problem.reference.point(x[cl.X_S])
    sd = x[cl.X_SD]
    h = np.empty(12)
    h[:5] = np.minimum(se, 1.0)
    h[5:10] = np.minimum(sz / eps, 1.0)
    h[10] = min(1.0, *(se / np.maximum(np.abs(d1), 1e-12)), *(sz / np.maximum(eps * np.abs(d2 * sd), 1e-12)),
                *(abs(x[cl.X_S] - k) for k in KNOTS))
    h[11] = min(1.0, *(sz / np.maximum(eps * np.abs(d1), 1e-12)))
    return frac * h


def fd_jacobian(fun, x, steps, levels=3):
    """Central differences of fun at x[:steps.size] with steps h, h/2, h/4, Richardson-extrapolated
    (error O(h^6)); also returns the noise floor of each entry: NOISE eps (|f| + |df/dx| |x|) / h, the
    round-off of fun (its inputs' round-off carried by the derivative: e = q - q^d(s) loses the
    digits of q) over the step."""
    f0 = fun(x)
    cols = []
    for j, h in enumerate(steps):
        table = []
        for level in range(levels):
            hh = h / 2**level
            xp, xm = x.copy(), x.copy()
            xp[j] += hh
            xm[j] -= hh
            row = [(fun(xp) - fun(xm)) / (2 * hh)]
            for k in range(level):
                row.append((4 ** (k + 1) * row[k] - table[-1][k]) / (4 ** (k + 1) - 1))
            table.append(row)
        cols.append(table[-1][-1])
    fd = np.array(cols).T
    level = NOISE * np.finfo(float).eps * (np.abs(f0) + np.abs(fd) @ (np.abs(x[:steps.size]) + 1.0))
    return fd, level[:, None] * (2 ** (levels - 1) / steps)[None, :]


def _agreement(exact, fd, floor):
    """Largest relative difference over the entries above the noise floor, and whether every entry
    below it agrees to that floor."""
    diff = np.abs(exact - fd)
    big = np.abs(exact) > floor / FD_TOL
    rel = float(np.max(diff[big] / np.abs(exact[big]))) if big.any() else 0.0
    return rel, bool(np.all(diff[~big] <= floor[~big] + FD_TOL * np.abs(exact[~big])))


def jacobian_agreement(problem, x, mode):
    """(relative agreement, below-floor agreement, jac, grads) of rhs_jacobian at one state."""
    jac, grads, code = clj.closed_loop_jacobian(x, *_args(problem), mode)
    assert code == 0
    fd, floor = fd_jacobian(lambda y: _f(problem, y, mode), x, fd_steps(problem, x))
    rel, ok = _agreement(jac, fd, floor)
    return rel, ok, jac, grads


# ---- the cases -------------------------------------------------------------------------------------

CASES = {  # name: (config file, overrides, modes)
    "law1": (None, [], [laws.MODE_NATURAL]),
    "law1-plant-error": (ERROR, [], [laws.MODE_NATURAL]),
    "law1-table": (None, TABLE, [laws.MODE_NATURAL]),
    "law1-table-plant-error": (ERROR, TABLE, [laws.MODE_NATURAL]),
    "law2": (None, ["control.law=2"], [laws.MODE_FREE, laws.MODE_HEEL, laws.MODE_TOE]),
    "law2-plant-error": (ERROR, ["control.law=2"], [laws.MODE_FREE, laws.MODE_HEEL, laws.MODE_TOE]),
    "law2-kvs2-plant-error": (ERROR, ["control.law=2", "control.kvs=2"], [laws.MODE_FREE, laws.MODE_HEEL, laws.MODE_TOE]),
}
KINDS = ("series", "corner", "pow", "mixed")
N_STATES = 4  # per kind, case and mode


@pytest.mark.parametrize("case", list(CASES))
def test_rhs_jacobian_equals_finite_differences(case):
    """Every entry of d(ddq, sddot)/d(q, dq, s, sdot) agrees with Richardson central differences of
    closed_loop to 1e-7 relative (entries above the differences' noise floor; the others to it)."""
    path, overrides, modes = CASES[case]
    problem = _problem(path, overrides)
    rng = np.random.default_rng(list(CASES).index(case))
    worst = 0.0
    for kind in KINDS:
        for x in _states(problem, rng, kind, N_STATES):
            for mode in modes:
                rel, ok, _, _ = jacobian_agreement(problem, x, mode)
                assert ok, (case, kind, mode)
                assert rel < FD_TOL, (case, kind, mode, rel)
                worst = max(worst, rel)
    assert worst > 0.0


def test_series_and_pow_regimes_are_exercised():
    """The state kinds reach both evaluations of rhs: all-series (its first branch) and per-value, with
    pow() for some arguments and the series for others."""
    problem = _problem()
    rng = np.random.default_rng(7)
    delta = problem.ctrl[cl.K_DELTA]
    seen = set()
    for kind in KINDS:
        for x in _states(problem, rng, kind, N_STATES):
            w = np.zeros(cl.W_SIZE)
            cl.rhs(x, np.empty(cl.N_X), np.empty(cl.N_AUX), *_args(problem), w, True, laws.MODE_NATURAL, _tag(problem))
            u = np.concatenate([w[cl.W_E:cl.W_E + 5], w[cl.W_Z:cl.W_Z + 5], w[cl.W_PHI:cl.W_PHI + 5]])**2 / delta**2
            if np.all(u < cl.SERIES_U):
                seen.add("all-series")
            else:
                seen.update("series" if ui < cl.SERIES_U else "pow" for ui in u[5:])
    assert seen == {"all-series", "series", "pow"}


@pytest.mark.parametrize("case", ["law2", "law2-plant-error"])
def test_law2_gradients_of_target_u1_u2(case):
    """grads = (d sddot^d, d u1, d u2) in every mode; row 5 of jac is the row of the branch in use,
    MODE_NATURAL taking the branch aux[A_MODE] reports."""
    path, overrides, _ = CASES[case]
    problem = _problem(path, overrides)
    rng = np.random.default_rng(3)
    for kind in KINDS:
        for x in _states(problem, rng, kind, 2):
            rows = {}
            for mode in (laws.MODE_FREE, laws.MODE_HEEL, laws.MODE_TOE):
                jac, grads, _ = clj.closed_loop_jacobian(x, *_args(problem), mode)
                rows[mode] = (jac, grads)
                fd, floor = fd_jacobian(lambda y: _f(problem, y, mode)[-1:], x, fd_steps(problem, x))
                rel, ok = _agreement(grads[mode][None, :], fd, floor)
                assert ok and rel < FD_TOL, (kind, mode, rel)
                np.testing.assert_array_equal(jac[5], grads[mode])
            for mode in (laws.MODE_HEEL, laws.MODE_TOE):
                np.testing.assert_array_equal(rows[mode][1], rows[laws.MODE_FREE][1])
            natural = int(cl.closed_loop(x, *_args(problem), laws.MODE_NATURAL)[1][cl.A_MODE])
            jac, grads, _ = clj.closed_loop_jacobian(x, *_args(problem), laws.MODE_NATURAL)
            np.testing.assert_array_equal(jac, rows[natural][0])
            # the target (28) depends on s and sdot only
            assert not grads[0, :10].any()


def test_law1_has_no_law2_gradients():
    problem = _problem()
    x = _states(problem, np.random.default_rng(0), "pow", 1)[0]
    _, grads, code = clj.closed_loop_jacobian(x, *_args(problem), laws.MODE_NATURAL)
    assert code == 0 and not grads.any()


def test_jacobian_reads_only_what_rhs_left():
    """rhs_jacobian after rhs at the same state gives the same result whatever was in the workspace
    before rhs (a workspace used at another state, or filled with NaN)."""
    problem = _problem(ERROR, ["control.law=2"])
    rng = np.random.default_rng(11)
    x, y = _states(problem, rng, "pow", 1)[0], _states(problem, rng, "series", 1)[0]
    ref, _, _ = clj.closed_loop_jacobian(x, *_args(problem), laws.MODE_NATURAL)
    for fill in (y, None):
        w = np.full(cl.W_SIZE, np.nan)
        aux = np.empty(cl.N_AUX)
        if fill is not None:
            cl.rhs(fill, np.empty(cl.N_X), aux, *_args(problem), w, True, laws.MODE_NATURAL, _tag(problem))
            jac, grads = np.empty((6, 12)), np.empty((3, 12))
            clj.rhs_jacobian(fill, aux, *_args(problem), w, laws.MODE_NATURAL, jac, grads, _tag(problem))
        for full in (True, False):
            cl.rhs(x, np.empty(cl.N_X), aux, *_args(problem), w, full, laws.MODE_NATURAL, _tag(problem))
            jac, grads = np.full((6, 12), np.nan), np.full((3, 12), np.nan)
            assert clj.rhs_jacobian(x, aux, *_args(problem), w, laws.MODE_NATURAL, jac, grads, _tag(problem)) == 0
            np.testing.assert_array_equal(jac, ref)


# ---- the model terms on their own ----------------------------------------------------------------------


def _model_states(rng):
    q = rng.uniform([-0.1, 2.2, -0.1, 1.8, -0.8], [1.2, 4.0, 1.5, 4.0, 0.8])
    return q, rng.uniform(-4, 4, 5), rng.uniform(-20, 20, 5), rng.uniform(-2, 2, 5), rng.uniform(-30, 30, 5)


def _cop_scalars(p, q, dq, u, v):
    M, h, _, jac, quad = core.dynamics_terms(p, q, dq)
    n0, nl, h0, hl = core.cop_coefficients(p, M, h, jac, quad)
    return np.array([n0 @ u, nl @ u, n0 @ v + h0, nl @ v + hl, h0, hl])


@pytest.mark.parametrize("plant", [False, True])
def test_model_term_derivatives_equal_finite_differences(plant):
    """d(M ddq)/dq, dh/dq, dh/d dq and the gradients of the CoP coefficients (11) along fixed vectors
    agree with Richardson central differences of dynamics_terms / cop_coefficients."""
    p = _problem(ERROR).pp if plant else _problem().pc
    rng = np.random.default_rng(5)
    steps = np.full(5, 1e-3)
    for _ in range(10):
        q, dq, ddq, u, v = _model_states(rng)
        dmw_h, dh_ddq, cg = mj.model_jacobian(p, q, dq, ddq, u, v)
        dh, _, _ = mj.model_jacobian(p, q, dq, np.zeros(5), u, v)

        def gamma(qq, w=ddq):
            M, h, _, _, _ = core.dynamics_terms(p, qq, dq)
            return M @ w + h

        checks = [
            (dmw_h, lambda qq: gamma(qq)),
            (dh, lambda qq: gamma(qq, np.zeros(5))),
            (dmw_h - dh, lambda qq: core.dynamics_terms(p, qq, dq)[0] @ ddq),
            (dh_ddq, lambda dd: core.dynamics_terms(p, q, dd)[1]),
            (cg[:4], lambda qq: _cop_scalars(p, qq, dq, u, v)[:4]),
            (cg[4:], lambda dd: _cop_scalars(p, q, dd, u, v)[4:]),
        ]
        for i, (exact, fun) in enumerate(checks):
            at = dq if i in (3, 5) else q
            fd, _ = fd_jacobian(fun, at.copy(), steps)
            scale = np.max(np.abs(exact))
            np.testing.assert_allclose(exact, fd, rtol=0, atol=1e-10 * scale, err_msg=str(i))


def test_fused_difference_equals_the_two_model_jacobians():
    """gamma_difference_b_into (the plant-error path of rhs_jacobian) = gamma_jacobian_b_into of the
    controller's model minus that of the plant."""
    pc, pp = _problem().pc, _problem(ERROR).pp
    rng = np.random.default_rng(9)
    for _ in range(5):
        q, dq, uc, up, _ = _model_states(rng)
        x = np.concatenate([q, dq])
        w = np.zeros(2 * core.TB_SIZE + 10)
        core.model_terms(pc, x, 0, w, 0)
        core.model_terms(pp, x, 0, w, core.TB_SIZE)
        w[2 * core.TB_SIZE:] = np.concatenate([uc, up])
        X, XD = np.full(25, np.nan), np.full(25, np.nan)
        mj.gamma_difference_b_into(pc, w, 0, 2 * core.TB_SIZE, pp, core.TB_SIZE, 2 * core.TB_SIZE + 5, X, 0, XD, 0)
        Y, YD = np.zeros(25), np.zeros(25)
        mj.gamma_jacobian_b_into(pc, w, 0, w, 2 * core.TB_SIZE, 1.0, Y, 0, YD, 0)
        mj.gamma_jacobian_b_into(pp, w, core.TB_SIZE, w, 2 * core.TB_SIZE + 5, -1.0, Y, 0, YD, 0)
        np.testing.assert_allclose(X, Y, rtol=1e-12, atol=1e-12 * np.abs(Y).max())
        np.testing.assert_allclose(XD, YD, rtol=1e-12, atol=1e-12 * np.abs(YD).max())


# ---- actuator saturation -----------------------------------------------------------------------------


def _limit_between(torques):
    """A limit in the widest gap between the sorted |Gamma_i| (at least one joint above it), so that
    the saturated set does not change within the differences' steps."""
    t = np.sort(np.abs(torques))
    gaps = t[1:] - t[:-1]
    k = int(np.argmax(gaps))
    return 0.5 * (t[k] + t[k + 1])


@pytest.mark.parametrize("case", ["law1-plant-error", pytest.param("law2-plant-error", marks=pytest.mark.slow),
                                  pytest.param("law1", marks=pytest.mark.slow)])
def test_jacobian_stays_exact_under_saturation(case):
    """With torques saturated at the actuator limit (constant there, derivative zero), rhs_jacobian
    still equals the Richardson differences of closed_loop to 1e-7, nominal plant or not; and the
    applied torques never exceed the limit."""
    path, overrides, modes = CASES[case]
    base = _problem(path, overrides)
    rng = np.random.default_rng(11)
    saturated = 0
    for x in _states(base, rng, "pow", 2 if case == "law1-plant-error" else 4):
        for mode in modes:
            _, aux, _ = cl.closed_loop(x, *_args(base), mode)
            limit = _limit_between(aux[cl.A_TQ:cl.A_TQ + 5])
            problem = base.with_ctrl(K_TQ_LIMIT=limit)
            _, aux_s, _ = cl.closed_loop(x, *_args(problem), mode)
            assert np.all(np.abs(aux_s[cl.A_TQ:cl.A_TQ + 5]) <= limit)
            mask = int(aux_s[cl.A_SAT])
            assert mask != 0
            saturated += bin(mask).count("1")
            rel, ok, jac, _ = jacobian_agreement(problem, x, mode)
            assert ok and rel < FD_TOL, (case, mode, rel)
            jac0, _, _ = clj.closed_loop_jacobian(x, *_args(base), mode)
            assert np.max(np.abs(jac - jac0)) > 1e-3 * np.max(np.abs(jac0))  # saturation did change it
    assert saturated >= 2
