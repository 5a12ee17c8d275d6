"""The toe-rotation sub-phase's rows of the zero-dynamics table (copwalk.core.toe) against first
principles: the angular momentum about the toe and the centre of mass of the robot rotated about its
toe, built link by link from the joint positions (not from the model's C, mu, a), differentiated in
time along a motion s(t) on the path."""

from __future__ import annotations

import math

import numpy as np
import pytest

from copwalk.config import load_config, with_overrides
from copwalk.core import biped as core
from copwalk.core import zd_table as zt
from copwalk.core.path import path_point
from copwalk.core.toe import foot_angle
from copwalk.problem import Problem

TOE = "path.toe_roll={start: 0.7, angle: 8}"


@pytest.fixture(scope="module")
def problem():
    return Problem.build(with_overrides(load_config(), [TOE]), check=False)


def _bodies(p, q, qf):
    """(CoM positions (5, 2) from the toe, link directions (5,)) of the robot at absolute q with the
    foot at qf about the toe: the stance ankle at R(qf) (-l_max, h_p)."""
    lmax, hp = p[core.P_LMAX], p[core.P_HP]
    ankle = np.array([-lmax * np.cos(qf) + hp * np.sin(qf), lmax * np.sin(qf) + hp * np.cos(qf)])
    j = core.joint_positions(np.real(p).astype(q.dtype) if q.dtype.kind == "c" else p, q) + ankle
    ank, knee, hip, head, sknee, sank = j
    L = p[core.P_LEN : core.P_LEN + 5]
    d = p[core.P_COM : core.P_COM + 5]
    b = core.link_angles(q)
    u2 = np.array([np.sin(b[2]), np.cos(b[2])])
    com = np.array([knee + d[0] * (ank - knee) / L[0], hip + d[1] * (knee - hip) / L[1], hip + d[2] * u2,
                    hip + d[3] * (sknee - hip) / L[3], sknee + d[4] * (sank - sknee) / L[4]])
    return com, b


def _motion(problem, s0, v, a):
    coeffs = problem.reference.coeffs
    p = problem.pc

    def at(t):
        s = s0 + v * t + 0.5 * a * t * t
        q = path_point(coeffs.astype(complex), complex(s))[0] if isinstance(s, complex) else path_point(coeffs, s)[0]
        qf = foot_angle(p.astype(complex), complex(s), 0)[0] if isinstance(s, complex) else foot_angle(p, s, 0)[0]
        return q, qf
    return at


def _momentum_and_com(problem, at, t):
    """sigma about the toe and m r_G at time t (velocities by complex step: exact to round-off)."""
    p = problem.pc
    h = 1e-20
    q, qf = at(t + 1j * h)
    com, b = _bodies(p, q, qf)
    m = p[core.P_LINK_MASS : core.P_LINK_MASS + 5]
    inertia_c = p[core.P_INERTIA : core.P_INERTIA + 5] - m * p[core.P_COM : core.P_COM + 5] ** 2
    r = np.real(com)
    vel = np.imag(com) / h
    db = np.imag(b) / h
    sigma = float(np.sum(inertia_c * db) + np.sum(m * (r[:, 1] * vel[:, 0] - r[:, 0] * vel[:, 1])))
    return sigma, m @ r, m @ vel, m @ r[:, 0]


@pytest.mark.parametrize("s0", [0.72, 0.85, 0.97])
def test_toe_row_is_the_moment_balance_about_the_toe(problem, s0):
    v, a = 1.7, -2.3
    at = _motion(problem, s0, v, a)
    k = 2e-4  # truncation ~k^4: 1e-11 of the moments here, round-off ~1e-12
    w = np.array([1.0, -8.0, 0.0, 8.0, -1.0]) / (12 * k)  # 4th order central differences
    samples = [_momentum_and_com(problem, at, t) for t in (-2 * k, -k, 0.0, k, 2 * k)]
    dsigma = sum(wi * smp[0] for wi, smp in zip(w, samples))
    acc = sum(wi * smp[2] for wi, smp in zip(w, samples))  # m dv_G/dt
    p = problem.pc
    g = p[core.P_G]
    moment = samples[2][3] * g  # sum m_i g x_i about the toe
    row = zt.build_table(p, problem.reference.coeffs, problem.cop, problem.lp, np.array([s0, s0, s0]))[0]
    assert row[zt.C_PHASE] == 1.0 and row[zt.C_LD] == p[core.P_LMAX]
    sd2 = v * v
    toe_row = (row[zt.C_D0] + row[zt.C_LD] * row[zt.C_DL]) * a + (row[zt.C_A0] + row[zt.C_LD] * row[zt.C_AL]) * sd2 \
        + row[zt.C_G0] + row[zt.C_LD] * row[zt.C_GL]
    scale = abs(moment) + abs(dsigma)
    assert abs(toe_row - (dsigma - moment)) < 1e-9 * scale
    rx = row[zt.C_RX1] * a + row[zt.C_RX2] * sd2
    rz = row[zt.C_DL] * a + row[zt.C_AL] * sd2 + row[zt.C_GL]
    mg = p[core.P_MASS] * g
    assert abs(rx - acc[0]) < 1e-9 * mg
    assert abs(rz - (acc[1] + mg)) < 1e-9 * mg


def test_flat_rows_unchanged_before_s_r(problem):
    flat = Problem.build(load_config(), check=False)
    s = np.array([0.3, 0.5, 0.7])  # 0.7 = s_r taken from the left at an interval's end
    a = zt.build_table(problem.pc, flat.reference.coeffs, flat.cop, flat.lp, s)
    b = zt.build_table(flat.pc, flat.reference.coeffs, flat.cop, flat.lp, s)
    assert np.array_equal(a, b)


def test_rotation_row_at_s_r_is_the_cop_equation_at_the_toe(problem):
    """At s_r from the right the foot is still flat (q_f = q_f' = 0): the toe row is (11) with l = l_max."""
    p = problem.pc
    s_r = 0.7
    coeffs = problem.reference.coeffs
    right = zt.build_table(p, coeffs, problem.cop, problem.lp, np.array([s_r, 0.75, 0.8]))[0]
    left = zt.build_table(p, coeffs, problem.cop, problem.lp, np.array([0.6, 0.65, s_r]))[2]
    lmax = p[core.P_LMAX]
    for c0, cl in ((zt.C_D0, zt.C_DL), (zt.C_G0, zt.C_GL)):
        assert math.isclose(right[c0] + lmax * right[cl], left[c0] + lmax * left[cl], rel_tol=1e-13, abs_tol=1e-12)
    assert right[zt.C_DL] == pytest.approx(left[zt.C_DL], rel=1e-13)
