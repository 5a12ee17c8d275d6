"""The config hashes of the shipped input configs, pinned: results' rerun detection, sweep resume and
the provenance of every stored file compare them, so a schema change must leave them as they were
(copwalk/config/keys.py, the hash rule). The values are those of copwalk before the key contract
(commit 4a53f2f), printed by the loop below; configs/optimized/ are the optimiser's outputs and are
not pinned here (regenerating one may legitimately change its hash)."""

from __future__ import annotations

from pathlib import Path

import pytest

from copwalk.config import config_hash, load_config

ROOT = Path(__file__).resolve().parents[2]

SHIPPED = {
    "configs/paper.yaml": "0064ec41ec1dc4cf",
    "configs/paper-model-error.yaml": "cbb8b60e45f5186a",
    "configs/rabbit-point-foot.yaml": "213d8a96de76a762",
}
SPEC_BASES = {
    "configs/sweeps/cop-profile.yaml": "0064ec41ec1dc4cf",
    "configs/sweeps/kvs-basin.yaml": "1c36d6cc0d9dd440",
    "configs/sweeps/mfpt.yaml": "081e5529b4f29af4",
    "configs/sweeps/model-error.yaml": "cbb8b60e45f5186a",
}
# a non-default value in each section and key added after 0.1: the section written whole, as before
OVERRIDES = {
    ("push.phases=3",): "316cbde3ecdd76ef",
    ("actuators.torque_limit=paper",): "efcc54ebf21500b2",
    ("sim.restart=paper",): "7ebcaea037c811ed",
    ("mfpt.bins=500",): "bc93065390817f69",
    ("terrain.distribution=normal", "terrain.sigma=0.01"): "046dea42b15bd851",
    ("optimize.objective=basin",): "5f05be060b4d6e74",
    ("optimize.speed=1.2", "control.law=2"): "2d50508ff6cd033e",
    ("cop.profile=table", "cop.s=[0,1]", "cop.l=[0,0.1]"): "6ce0950be496575b",
}


def test_the_default_config_keeps_its_hash():
    assert config_hash(load_config()) == "0064ec41ec1dc4cf"


@pytest.mark.parametrize("path", sorted(SHIPPED))
def test_shipped_configs_keep_their_hashes(path):
    assert config_hash(load_config(ROOT / path)) == SHIPPED[path]


@pytest.mark.parametrize("path", sorted(SPEC_BASES))
def test_sweep_bases_keep_their_hashes(path):
    from copwalk.sweep.spec import load_spec

    assert config_hash(load_spec(ROOT / path).base) == SPEC_BASES[path]


@pytest.mark.parametrize("sets", sorted(OVERRIDES), ids=" ".join)
def test_configs_with_later_sections_keep_their_hashes(sets):
    assert config_hash(load_config(overrides=list(sets))) == OVERRIDES[sets]
