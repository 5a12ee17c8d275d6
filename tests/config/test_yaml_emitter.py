"""The canonical YAML (``copwalk.config.to_yaml``, whose sha256 is every result's config hash) is emitted by
PyYAML's C emitter where it is built: its text must be the Python emitter's, so that no hash depends on which
one a machine has (tests/config/test_config_hashes.py pins the hashes themselves)."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from copwalk.config import load_config
from copwalk.config import loader

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "configs").rglob("*.yaml") if "sweeps" not in p.parts)
# values of every kind a config holds: each choice key off its default, lists, negative zero, tiny and huge numbers
OVERRIDES = [
    (), ("control.law=2", "control.kvs=-0.0", "control.correction=bezier", "control.blend=0.8"),
    ("terrain.distribution=table", "terrain.heights=[-0.006, 0.0, 1e-300, 123456789.0]", "terrain.friction=0.7"),
    ("cop.profile=table", "cop.s=[0,0.5,1]", "cop.l=[0,-0.0,0]"), ("sim.restart=paper", "push.point=torso"),
    ("mfpt.model=reduced", "optimize.objective=basin", "actuators.torque_limit=paper"),
]


def _python_text(cfg) -> str:
    return yaml.dump(cfg.to_dict(), Dumper=yaml.SafeDumper, sort_keys=False, default_flow_style=None, width=1000,
                     allow_unicode=True)


@pytest.mark.parametrize("path", [None, *CONFIGS])
@pytest.mark.parametrize("sets", OVERRIDES)
def test_the_canonical_yaml_is_the_python_emitters(path, sets):
    cfg = load_config(path, list(sets))
    assert loader._dump(cfg) == _python_text(cfg)


def test_the_emitter_is_the_c_one_where_built():
    assert loader._DUMPER is getattr(yaml, "CSafeDumper", yaml.SafeDumper)
