"""Typed reading of a saved payload's fields, for the loaders of each kind of file
(``dmp.io``, ``cmp.io``): every error names the field at fault, e.g. "payload field
'basis.widths': ...", so a hand-edited or inconsistent file says what to fix.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy as np


_MISSING: Any = object()


class PayloadFields:
    """Typed reading of one JSON object of a payload, for the kinds' loaders.

    ``where`` is the object's dotted path in the payload ("" for the payload itself); every
    error is a ValueError naming the field, e.g. "payload field 'basis.widths': ...".
    """

    def __init__(self, data: Any, where: str = "") -> None:
        if not isinstance(data, dict):
            raise ValueError(f"payload field {where or 'payload'!r} must be a JSON object, "
                             f"got {_describe(data)}")
        self.data, self.where = data, where

    def path(self, name: str) -> str:
        return f"{self.where}.{name}" if self.where else name

    def error(self, name: str, problem: str) -> ValueError:
        return ValueError(f"payload field {self.path(name)!r}: {problem}")

    def expect(self, required: Iterable[str], optional: Iterable[str] = ()) -> None:
        """Every ``required`` field is present and no field is outside both lists."""
        required, optional = list(required), list(optional)
        for name in required:
            if name not in self.data:
                raise ValueError(f"payload is missing the field {self.path(name)!r}")
        known = set(required) | set(optional)
        for name in self.data:
            if name not in known:
                raise self.error(name, f"unknown field (known here: {', '.join(sorted(known))})")

    def has(self, name: str) -> bool:
        return name in self.data

    def get(self, name: str, default: Any = _MISSING) -> Any:
        if name in self.data:
            return self.data[name]
        if default is _MISSING:
            raise ValueError(f"payload is missing the field {self.path(name)!r}")
        return default

    def object(self, name: str) -> "PayloadFields":
        return PayloadFields(self.get(name), self.path(name))

    def text(self, name: str, *, choices: Iterable[str] | None = None,
             default: Any = _MISSING) -> str:
        value = self.get(name, default)
        if not isinstance(value, str):
            raise self.error(name, f"must be a string, got {_describe(value)}")
        if choices is not None and value not in (choices := tuple(choices)):
            raise self.error(name, f"{value!r} is not one of {', '.join(map(repr, choices))}")
        return value

    def boolean(self, name: str, *, default: Any = _MISSING) -> bool:
        value = self.get(name, default)
        if not isinstance(value, bool):
            raise self.error(name, f"must be true or false, got {_describe(value)}")
        return value

    def integer(self, name: str, *, minimum: int | None = None, default: Any = _MISSING) -> int:
        value = self.get(name, default)
        if not isinstance(value, int) or isinstance(value, bool):
            raise self.error(name, f"must be an integer, got {_describe(value)}")
        if minimum is not None and value < minimum:
            raise self.error(name, f"{value} is below the minimum {minimum}")
        return value

    def number(self, name: str, *, positive: bool = False, default: Any = _MISSING) -> float:
        value = self.get(name, default)
        if not _is_number(value):
            raise self.error(name, f"must be a number, got {_describe(value)}")
        x = _to_float(value)
        if not math.isfinite(x):
            raise self.error(name, f"{_shown(value)} is not a finite number")
        if positive and not x > 0:
            raise self.error(name, f"{_shown(value)} must be > 0")
        return x

    def vector(self, name: str, *, positive: bool = False) -> np.ndarray:
        """A non-empty list of finite numbers → 1-D float array."""
        value = self.get(name)
        array = self._numbers(name, value, "a list of numbers")
        if array.size == 0:
            raise self.error(name, "is empty")
        if positive and not np.all(array > 0):
            i = int(np.flatnonzero(~(array > 0))[0])
            raise self.error(name, f"entry {i} is {_shown(value[i])}; all entries must be > 0")
        return array

    def matrix(self, name: str) -> np.ndarray:
        """A non-empty list of equally long, non-empty lists of finite numbers → 2-D array."""
        value = self.get(name)
        if not isinstance(value, list) or not value:
            raise self.error(name, f"must be a non-empty list of rows, got {_describe(value)}")
        rows = [self._numbers(f"{name}[{i}]", row, "a list of numbers")
                for i, row in enumerate(value)]
        for i, row in enumerate(rows):
            if row.size == 0 or row.size != rows[0].size:
                raise self.error(name, f"row {i} has {row.size} entries, row 0 has "
                                       f"{rows[0].size}")
        return np.asarray(value, dtype=float)

    def _numbers(self, name: str, value: Any, expected: str) -> np.ndarray:
        if not isinstance(value, list):
            raise self.error(name, f"must be {expected}, got {_describe(value)}")
        for i, x in enumerate(value):
            if not _is_number(x):
                raise self.error(name, f"entry {i} must be a number, got {_describe(x)}")
            if not math.isfinite(_to_float(x)):
                raise self.error(name, f"entry {i} ({_shown(x)}) is not a finite number")
        return np.asarray(value, dtype=float)


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _to_float(value: int | float) -> float:
    try:
        return float(value)
    except OverflowError:  # an integer literal beyond the float range
        return math.inf


def _shown(value: Any) -> str:
    """``repr`` cut to a readable length (a hand edit can leave a 300-digit integer)."""
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:20]}...{text[-8:]} ({len(text)} characters)"


def _describe(value: Any) -> str:
    names = {dict: "an object", list: "a list", str: "a string", bool: "a boolean",
             type(None): "null", int: "an integer", float: "a number"}
    shown = _shown(value) if isinstance(value, (str, int, float)) else ""
    return f"{names.get(type(value), type(value).__name__)} {shown}".strip()


__all__ = ["FORMAT", "NOTE", "EditedFileWarning", "PayloadFields", "load_versioned",
           "read_versioned", "register_kind", "resign", "write_versioned"]


__all__ = ["PayloadFields"]
