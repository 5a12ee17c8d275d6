"""The robustness sections: actuators, terrain, push, mfpt and sim.restart."""

from __future__ import annotations

import pytest

from copwalk.config import ConfigError, config_hash, load_config, to_yaml
from copwalk.config.loader import with_overrides

# the canonical YAML hash of the packaged config before these sections existed (0.1 files carry it)
PAPER_HASH = "0064ec41ec1dc4cf"


def test_defaults_leave_the_canonical_yaml_unchanged():
    cfg = load_config()
    assert config_hash(cfg) == PAPER_HASH
    text = to_yaml(cfg)
    for key in ("actuators", "terrain", "push:", "mfpt", "restart"):
        assert key not in text
    assert cfg.actuators.torque_limit is None and cfg.terrain.distribution == "flat" and cfg.sim.restart == "projection"


def test_non_defaults_are_written_and_round_trip(tmp_path):
    cfg = load_config(overrides=["actuators.torque_limit=paper", "terrain.distribution=normal", "terrain.sigma=0.01",
                                 "terrain.seed=7", "sim.restart=paper", "push.point=torso", "mfpt.bins=500"])
    assert cfg.actuators.torque_limit == 150.0
    path = tmp_path / "c.yaml"
    path.write_text(to_yaml(cfg))
    again = load_config(path)
    assert again == cfg and config_hash(again) == config_hash(cfg) != PAPER_HASH
    assert with_overrides(cfg, ["push.phases=3"]).terrain == cfg.terrain


@pytest.mark.parametrize("override, key, fragment", [
    ("actuators.torque_limit=-1", "actuators.torque_limit", "must be > 0"),
    ("actuators.torque_limit=lots", "actuators.torque_limit", "'paper'"),
    ("terrain.distribution=gauss", "terrain.distribution", "expected one of flat, normal"),
    ("terrain.sigma=-0.01", "terrain.sigma", ">= 0"),
    ("terrain.distribution=table", "terrain.heights", "at least one height"),
    ("sim.restart=projectoin", "sim.restart", "did you mean 'projection'"),
    ("push.pont=hip", "push.pont", "did you mean 'point'"),
    ("mfpt.bins=3", "mfpt.bins", "between 10 and 20000"),
    ("mfpt.section=0.95", "mfpt.section", "[0.05, 0.85]"),
])
def test_errors_are_one_line_and_name_the_key(override, key, fragment):
    with pytest.raises(ConfigError) as exc:
        load_config(overrides=[override])
    text = str(exc.value)
    assert "\n" not in text and f": {key}: " in text and fragment in text, text
