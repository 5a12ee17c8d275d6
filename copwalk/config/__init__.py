"""Configuration: the one place where YAML becomes validated, frozen parameters.

>>> from copwalk.config import load_config, with_overrides, to_yaml, config_hash
>>> cfg = load_config()                                   # the paper (copwalk/data/paper.yaml)
>>> cfg = load_config("my.yaml", ["control.kvs=2"])       # my.yaml merged over the paper, then --set
>>> cell = with_overrides(cfg, {"cop.end": 0.15})         # a new, re-validated Config

Contract
--------
* A user file is merged over the packaged ``paper.yaml``: any key it does not give keeps the paper's
  value, so ``control: {law: 2}`` is a complete file. An empty section (``robot:``) keeps the defaults.
* Overrides are ``"dotted.key=value"`` strings (the value is read as YAML, so ``[1, 0, 0, 0, 0]``,
  ``cyclic`` and ``1e-9`` work) or a mapping ``{dotted key: value}`` (values taken as given). The last
  component may index a list: ``sim.joint_offset[0]=2``. Overrides are applied in order after the merge.
* Everything a config says about itself is validated once, here; any problem raises
  :class:`ConfigError` whose ``str`` is one line ``<source>: <dotted.key>: <problem>``. When the
  offending value came from an override the line ends with ``[override: key=value]``. The checks that
  need the robot's model (double support at q^d(1), an admissible path and impact) run when a
  :class:`copwalk.problem.Problem` is built, and fail with the same kind of line.
* Units are the file's: angles in degrees (``PathConfig.*_rad`` give radians), lengths in m, masses in
  kg, inertias in kg m^2 about the link's proximal joint, times in s.
* Numbers are stored as ``float`` (ints accepted, booleans rejected), lists as tuples. Fields that the
  chosen CoP profile does not use are reset to their empty defaults, so they never change the hash.
* :func:`to_yaml` is canonical (schema order, no comments, ``source`` excluded) and round-trips through
  :func:`load_config`; :func:`config_hash` hashes it. ``Config`` equality ignores ``source``.
* Every key is declared once in ``schema.py`` by :func:`copwalk.config.keys.key` (or ``section``): its
  default, unit (:func:`unit_of`), check and doc. A key added after 0.1 gives ``since`` and is left out
  of the canonical YAML at its default, so adding one never changes an existing hash (``keys.py``).

This package imports nothing else of copwalk but :mod:`copwalk.errors`: it is the leaf of the flow
config -> problem -> analyses.
"""

from copwalk.config.loader import (config_from_dict, config_hash, load_config, parse_yaml, read_yaml_file, to_yaml,
                                   with_overrides)
from copwalk.config.schema import (COP_PROFILES, PACKAGED_SOURCE, AnalysisConfig, Config, OptimizeConfig, ControlConfig,
                                   CopConfig, FootParams, LinkError, LinkParams, PathConfig, PlantErrorConfig,
                                   RobotConfig, SimConfig, ToeRollConfig, unit_of)
from copwalk.errors import ConfigError

__all__ = [
    "AnalysisConfig",
    "COP_PROFILES",
    "Config",
    "ConfigError",
    "ControlConfig",
    "CopConfig",
    "FootParams",
    "LinkError",
    "LinkParams",
    "OptimizeConfig",
    "PACKAGED_SOURCE",
    "PathConfig",
    "ToeRollConfig",
    "PlantErrorConfig",
    "RobotConfig",
    "SimConfig",
    "config_from_dict",
    "config_hash",
    "load_config",
    "parse_yaml",
    "read_yaml_file",
    "to_yaml",
    "unit_of",
    "with_overrides",
]
