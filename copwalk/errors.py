"""Exceptions that cross layers; a light module so the CLI can catch them without heavy imports."""


class ResultFileError(ValueError):
    """A result file is missing, of the wrong kind, lacks a dataset, or cannot be written; str says which."""
