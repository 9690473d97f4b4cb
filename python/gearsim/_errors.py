"""Exceptions raised by gearsim."""

from __future__ import annotations


class ConfigError(ValueError):
    """Invalid input: a configuration, study or optimisation file, or an override.

    ``problems`` lists every problem found, each a dict with ``file``, ``field``,
    ``value`` and ``rule``; ``file``, ``field``, ``value`` and ``rule`` are the first
    one's, for the common case of a single problem.
    """

    def __init__(self, message: str, problems: list[dict[str, str]]):
        super().__init__(message)
        self.problems = list(problems)
        first = self.problems[0] if self.problems else {}
        self.file = first.get("file", "")
        self.field = first.get("field", "")
        self.value = first.get("value", "")
        self.rule = first.get("rule", "")
