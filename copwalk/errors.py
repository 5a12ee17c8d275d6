"""Exceptions that cross layers; a light module so the CLI can catch them without heavy imports."""


class ConfigError(Exception):
    """A configuration problem; ``str`` is one line ``<source>: <dotted.key>: <problem>``."""

    def __init__(self, source: str, key: str, problem: str):
        super().__init__(source, key, problem)
        self.source = source
        self.key = key
        self.problem = problem

    def __str__(self) -> str:
        parts = [self.source, self.key, self.problem] if self.key else [self.source, self.problem]
        return ": ".join(" ".join(str(p).split()) for p in parts)


class ResultFileError(ValueError):
    """A result file is missing, of the wrong kind, lacks a dataset, or cannot be written; str says which."""
