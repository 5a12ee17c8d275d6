"""The stability groups of a poincare file (docs/hdf5.md): ``/floquet`` (the full-order multipliers,
:mod:`copwalk.analysis.floquet`), ``/gsn`` (the gait sensitivity norm, :mod:`copwalk.analysis.gsn`)
and ``/sensitivity`` (derivatives of the gait by config key, :mod:`copwalk.analysis.sensitivity`).

They are added to a finished poincare file in one atomic update (a copy renamed over the original),
so that an interruption leaves the file as it was.
"""

from __future__ import annotations

import json
import os

import h5py
import numpy as np

from copwalk.outcomes import Outcome
from copwalk.storage import atomic_h5, get, get_attr, put, put_attrs, read_attrs

_FLOQUET_SCALARS = {  # attributes of /floquet: (units, type)
    "converged": ("", bool), "sdot_start": ("1/s", float), "sdot_end": ("1/s", float), "period": ("s", float),
    "fd_step": ("", float), "fd_change": ("", float), "dominant_change": ("", float),
    "newton_iterations": ("", int), "residual": ("", float), "reduced_fixed_point": ("1/s", float),
    "reduced_slope": ("", float), "law": ("", int), "rtol": ("", float), "atol": ("", float),
}


def write_stability(path: str | os.PathLike, floquet=None, gsn=None, sensitivity=None) -> None:
    """Add (or replace) whichever of /floquet, /gsn and /sensitivity is given, in one atomic update."""
    with atomic_h5(path, update=True) as f:
        if floquet is not None:
            _put_floquet(f, floquet)
        if gsn is not None:
            _put_gsn(f, gsn)
        if sensitivity is not None:
            _put_sensitivity(f, sensitivity)
        from copwalk.storage.labels import label_stability

        label_stability(f)  # netCDF dimension scales on the new groups


def _fresh(f: h5py.File, name: str) -> h5py.Group:
    if name in f:
        del f[name]
    return f.create_group(name)


def _outcome(g) -> Outcome:
    """The stored outcome, by its label (the codes of the analyses' outcomes moved from 10-19 to 20-29)."""
    if "outcome_label" in g.attrs:
        return Outcome.from_label(str(get_attr(g, "outcome_label")))
    return Outcome(int(get_attr(g, "outcome")))


def _put_floquet(f: h5py.File, result) -> None:
    g = _fresh(f, "floquet")
    g.attrs["outcome"] = int(result.outcome)
    g.attrs["outcome_label"] = result.outcome.label
    g.attrs["floquet_method"] = result.method
    put_attrs(g, {key: getattr(result, key) for key in _FLOQUET_SCALARS}, _FLOQUET_SCALARS)
    g.attrs["section"] = "post-impact state z = (q [rad], dq [rad/s]) at s = 0, new labels"
    check = ("monodromy at the asked integrator tolerances (the reported one at 10x tighter; the estimate: the larger "
             "of this change and the one from a monodromy at 10x looser tolerances)" if result.method == "monodromy"
             else "central differences with half the step")
    put(g, "multipliers_real", np.real(result.multipliers), "", "Floquet multipliers (eigenvalues of "
        "DP at the fixed point), by decreasing modulus: real parts")
    put(g, "multipliers_imag", np.imag(result.multipliers), "", "imaginary parts")
    put(g, "multiplier_error", result.multiplier_error, "", "accuracy estimate of each multiplier: "
        "eigenvalue condition number x ||DP - DP_check||_2, DP_check by " + check)
    put(g, "multipliers_half_real", np.real(result.multipliers_half), "", f"the check ({check}): real parts")
    put(g, "multipliers_half_imag", np.imag(result.multipliers_half), "", "imaginary parts")
    how = ("the monodromy matrix (variational equations with saltation matrices)" if result.method == "monodromy"
           else "central differences")
    put(g, "jacobian", result.jacobian, "", f"DP(z*) by {how} (10 x 10)")
    put(g, "jacobian_half", result.jacobian_half, "", f"DP(z*) of the check ({check})")
    put(g, "fixed_state", result.fixed_state, "", "z* = (q [rad], dq [rad/s]) just after the impact")


def read_floquet(path: str | os.PathLike):
    """The :class:`copwalk.analysis.floquet.FloquetResult` stored in a poincare file, or None if there is
    none. Files written before 0.2 have no method (their multipliers are central differences: "fd")
    and no per-multiplier error (NaN)."""
    from copwalk.analysis.floquet import FloquetResult

    with h5py.File(path, "r") as f:
        if "floquet" not in f:
            return None
        g = f["floquet"]
        values = read_attrs(g, _FLOQUET_SCALARS)
        multipliers = get(g, "multipliers_real") + 1j * get(g, "multipliers_imag")
        method = str(get_attr(g, "floquet_method")) if "floquet_method" in g.attrs else "fd"
        error = get(g, "multiplier_error") if "multiplier_error" in g else np.full(len(multipliers), np.nan)
        values.update(
            outcome=_outcome(g), multipliers=multipliers,
            multipliers_half=get(g, "multipliers_half_real") + 1j * get(g, "multipliers_half_imag"),
            jacobian=get(g, "jacobian"), jacobian_half=get(g, "jacobian_half"), fixed_state=get(g, "fixed_state"),
            config_yaml=str(get_attr(f, "config")), method=method, multiplier_error=error,
        )
    return FloquetResult(**values)


def _put_gsn(f: h5py.File, gsn) -> None:
    from copwalk.analysis.gsn import DISTURBANCE_UNITS, INDICATOR_UNITS

    g = _fresh(f, "gsn")
    g.attrs["outcome"] = int(gsn.outcome)
    g.attrs["outcome_label"] = gsn.outcome.label
    g.attrs["spectral_radius"] = gsn.spectral_radius
    g.attrs["method"] = "H2 norm of the linearised step map by a discrete Lyapunov solve (Hobbelen & Wisse 2007)"
    put(g, "disturbances", np.array(gsn.disturbances, dtype=h5py.string_dtype()), "", "disturbance names")
    g["disturbances"].attrs["units"] = json_units([DISTURBANCE_UNITS[d] for d in gsn.disturbances])
    put(g, "indicators", np.array(gsn.indicators, dtype=h5py.string_dtype()), "", "gait indicator names")
    g["indicators"].attrs["units"] = json_units([INDICATOR_UNITS[i] for i in gsn.indicators])
    put(g, "norm", gsn.norm, "", "gait sensitivity norm of each disturbance, per its unit (see disturbances)")
    put(g, "error", gsn.error, "", "the larger of |norm - norm at the asked integrator tolerances| and "
        "|that - norm at 10x looser| (norm: at 10x tighter ones)")
    put(g, "pair", gsn.pair, "", "(indicator, disturbance) H2 norm of each indicator's response")
    for name in ("A", "B", "C", "D"):
        put(g, name, getattr(gsn, name), "", f"{name} of the linearised step map z' = A z + B w, y = C z + D w")


def json_units(units: list[str]) -> str:
    return json.dumps(units)


def read_gsn(path: str | os.PathLike):
    """The :class:`copwalk.analysis.gsn.GaitSensitivity` stored in a poincare file, or None."""
    from copwalk.analysis.gsn import GaitSensitivity

    with h5py.File(path, "r") as f:
        if "gsn" not in f:
            return None
        g = f["gsn"]
        names = lambda ds: tuple(v.decode() if isinstance(v, bytes) else str(v) for v in get(g, ds))  # noqa: E731
        return GaitSensitivity(
            outcome=_outcome(g), disturbances=names("disturbances"),
            indicators=names("indicators"), norm=get(g, "norm"), pair=get(g, "pair"), error=get(g, "error"),
            spectral_radius=float(get_attr(g, "spectral_radius")),
            A=get(g, "A"), B=get(g, "B"), C=get(g, "C"), D=get(g, "D"))


def _put_sensitivity(f: h5py.File, sens) -> None:
    from copwalk.analysis.sensitivity import QUANTITIES, UNITS

    g = _fresh(f, "sensitivity")
    g.attrs["method"] = ("complex step through the whole reduced pipeline (implicit function theorem at the "
                         "fixed point, Newton on the basin edges)")
    keys = list(sens.keys)
    put(g, "keys", np.array(keys, dtype=h5py.string_dtype()), "", "config keys (dotted)")
    put(g, "quantities", np.array(QUANTITIES, dtype=h5py.string_dtype()), "", "gait quantities")
    g["quantities"].attrs["units"] = json_units([UNITS[q] for q in QUANTITIES])
    put(g, "key_values", np.array([sens.key_values[k] for k in keys], float), "", "each key's value")
    put(g, "values", np.array([sens.values[q] for q in QUANTITIES], float), "", "each quantity at the config")
    d = np.array([[sens.derivatives[k][q] for q in QUANTITIES] for k in keys], float).reshape(len(keys),
                                                                                              len(QUANTITIES))
    put(g, "derivatives", d, "", "(key, quantity) d quantity / d key, in the quantity's units per the key's")


def read_sensitivity(path: str | os.PathLike):
    """The :class:`copwalk.analysis.sensitivity.Sensitivity` stored in a poincare file, or None."""
    from copwalk.analysis.sensitivity import Sensitivity

    with h5py.File(path, "r") as f:
        if "sensitivity" not in f:
            return None
        g = f["sensitivity"]
        text = lambda ds: [v.decode() if isinstance(v, bytes) else str(v) for v in get(g, ds)]  # noqa: E731
        keys, quantities = text("keys"), text("quantities")
        d, kv, vals = get(g, "derivatives"), get(g, "key_values"), get(g, "values")
    return Sensitivity(tuple(keys), {q: float(vals[j]) for j, q in enumerate(quantities)},
                       {k: {q: float(d[i, j]) for j, q in enumerate(quantities)} for i, k in enumerate(keys)},
                       {k: float(kv[i]) for i, k in enumerate(keys)})
