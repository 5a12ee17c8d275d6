"""The one shape of copwalk's registries (control laws, CoP profiles, sweep cell types, figure kinds):
a mapping from a name to its entry, filled by :meth:`Registry.register`, which refuses a name twice.
Imports nothing, so that any layer (the CLI's help included) can list a registry cheaply."""

from __future__ import annotations

from typing import TypeVar

T = TypeVar("T")


class Registry(dict):
    """{name: entry}, in the order of registration."""

    def __init__(self, what: str):
        super().__init__()
        self.what = what  # "sweep cell type", for the messages

    def register(self, name, entry: T) -> T:
        if name in self:
            raise ValueError(f"{self.what} {name!r} is registered twice")
        self[name] = entry
        return entry
