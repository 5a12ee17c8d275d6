"""Robots from other tools' descriptions: :mod:`copwalk.robot.urdf` reads a planar five-link walker
from a URDF into copwalk's ``robot:`` configuration section (docs/urdf.md)."""

from copwalk.robot.urdf import UrdfError, UrdfImport, import_urdf

__all__ = ["UrdfError", "UrdfImport", "import_urdf"]
