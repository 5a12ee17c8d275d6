"""Print docs/urdf.md's table: the largest difference of copwalk's M, h and impact map from Pinocchio's,
per quantity and robot, as tests/robot/test_pinocchio.py computes it (its `agreement`, the same states).

    python tools/pinocchio_numbers.py        # needs pinocchio; a few seconds once compiled
"""

from __future__ import annotations

import importlib.util
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    spec = importlib.util.spec_from_file_location("test_pinocchio", ROOT / "tests" / "robot" / "test_pinocchio.py")
    t = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(t)
    except BaseException as exc:  # pytest.importorskip raises Skipped, a BaseException
        sys.exit(f"pinocchio_numbers: {exc}")
    worst = {}
    for name in sorted(t.ROBOTS):
        urdf, armature, gravity, config_robot = t.ROBOTS[name]
        if config_robot is None:
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp) / "robot.yaml"
                out.write_text(t.import_urdf(urdf).to_yaml())
                robot = t.load_config(out).robot
        else:
            robot = config_robot()
        worst[name] = t.agreement(t.PinWalker(urdf, armature, gravity), t.pack_robot(robot))
    names = sorted(worst)
    print("| quantity | " + " | ".join(names) + " |\n|---|" + "---|" * len(names))
    for key in worst[names[0]]:
        print(f"| {key} | " + " | ".join(f"{worst[n][key]:.1e}" for n in names) + " |")


if __name__ == "__main__":
    main()
