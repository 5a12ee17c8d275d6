"""Break copwalk's model on purpose, one mutation at a time, and check that the Pinocchio cross-check
(tests/robot/test_pinocchio.py) fails for each (docs/urdf.md lists them).

    python tools/pinocchio_mutants.py        # about 20 s: JIT off, a scratch copy of the tree

Each mutant edits a scratch copy of the working tree (never the tree itself) and runs the test with
NUMBA_DISABLE_JIT=1, so no kernel is compiled. Prints KILLED or SURVIVED per mutant; exit status 1 if
any survives.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

MUTANTS = [  # (what, file, exact text, replacement)
    ("rotor term dropped from M", "copwalk/core/biped.py", "        w[om + 6 * i] += rotor\n", "        w[om + 6 * i] += 0.0 * rotor\n"),
    ("rotor on all five joints", "copwalk/core/biped.py", "    for i in range(4):\n        w[om + 6 * i] += rotor",
     "    for i in range(5):\n        w[om + 6 * i] += rotor"),
    ("shank CoM from the ankle, not the knee", "copwalk/core/biped.py", "    a[0, 0] = L[0] - d[0]", "    a[0, 0] = d[0]"),
    ("thigh CoM moved by 1 mm", "copwalk/core/biped.py", "    a[1, 0], a[1, 1] = L[0], L[1] - d[1]",
     "    a[1, 0], a[1, 1] = L[0], L[1] - d[1] - 0.001"),
    ("joint inertia taken as the CoM one", "copwalk/core/biped.py", "    inertia_com = inertia_joint - m * d * d",
     "    inertia_com = inertia_joint"),
    ("half the centrifugal terms of h dropped", "copwalk/core/biped.py", "            w[hb + k] -= t_jk * dbj2\n",
     "            w[hb + k] -= 0.0 * t_jk * dbj2\n"),
    ("gravity's sign in h", "copwalk/core/biped.py", "        w[hb + j] -= g * mu * sj\n", "        w[hb + j] += g * mu * sj\n"),
    ("impact: momentum term of the right-hand side dropped", "copwalk/core/impact.py",
     "        rhs[i] = acc - m * (j2[0, i] * jg_dq[0] + j2[1, i] * jg_dq[1])", "        rhs[i] = acc"),
    ("impact: old ankle's share of the impulse dropped", "copwalk/core/impact.py", "        impulse[r] += m * v_old[r]",
     "        impulse[r] += 0.0 * v_old[r]"),
    ("impact: landing-ankle term of A dropped", "copwalk/core/impact.py", "+ m * (d_i0 * d_j0 + d_i1 * d_j1)",
     "+ 0.0 * m * (d_i0 * d_j0 + d_i1 * d_j1)"),
    ("relabel with q1 and q2 swapped", "copwalk/core/impact.py", "    out[0] = q[2]\n    out[1] = q[3]\n",
     "    out[0] = q[3]\n    out[1] = q[2]\n"),
    ("importer: torso m d^2 scaled by 0.999", "copwalk/robot/urdf.py", '"inertia": _round(max(torso_i, 0.0) + torso_m * d * d)',
     '"inertia": _round(max(torso_i, 0.0) + torso_m * d * d * 0.999)'),
    ("importer: fixed links merged without the parallel-axis term", "copwalk/robot/urdf.py",
     " + link.mass * ((c[0] - com[0]) ** 2 + (c[2] - com[2]) ** 2)", ""),
    ("importer: Ixx read for Iyy", "copwalk/robot/urdf.py", "iyy += _EY @ self.rot[m] @ link.inertia @ self.rot[m].T @ _EY",
     "iyy += np.eye(3)[0] @ self.rot[m] @ link.inertia @ self.rot[m].T @ np.eye(3)[0]"),
    ("importer: gear ratio not squared", "copwalk/robot/urdf.py", 'values.get("gear_ratio", 1.0) ** 2', 'values.get("gear_ratio", 1.0)'),
    ("importer: CoM measured from the distal joint", "copwalk/robot/urdf.py", "            along = float(r @ u)\n",
     "            along = length - float(r @ u)\n"),
]


def main() -> int:
    survived = 0
    with tempfile.TemporaryDirectory() as tmp:
        scratch = Path(tmp) / "tree"
        shutil.copytree(ROOT, scratch, ignore=shutil.ignore_patterns(".git", "results", "__pycache__", "*.h5"))
        env = dict(os.environ, PYTHONPATH=str(scratch), NUMBA_DISABLE_JIT="1")
        for label, rel, old, new in MUTANTS:
            path = scratch / rel
            src = path.read_text()
            if src.count(old) != 1:
                print(f"STALE: {label}: the text to mutate is not in {rel} once")
                survived += 1
                continue
            path.write_text(src.replace(old, new))
            try:
                run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                                      "tests/robot/test_pinocchio.py"], cwd=scratch, env=env, capture_output=True, text=True)
            finally:
                path.write_text(src)
            killed = run.returncode != 0
            survived += not killed
            detail = next((line[:140] for line in run.stdout.splitlines() if line.startswith("E ")), "")
            print(f"{'KILLED' if killed else 'SURVIVED'}: {label}  {detail}")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main())
