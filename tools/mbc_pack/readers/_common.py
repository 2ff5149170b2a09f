"""Helpers shared by the text readers: decoding, number parsing, names.

Every helper raises ModelError with the "file:line" it is given, so that a
reader's messages all look alike: "head.obj:12: 'v' coordinate 'x1' is not a number".
"""
from __future__ import annotations

import math
import os
import re
from typing import List, Tuple

from ..model import ModelError

NAME_RE = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,15}")
NAME_RULE = "a name is a letter then up to 15 letters, digits or '_'"


def read_lines(path: str) -> List[str]:
    """The file's lines without line ends. UTF-8, falling back to Latin-1
    because older model files (CANDIDE's author line) are Latin-1."""
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise ModelError(path, f"cannot read: {exc.strerror or exc}") from exc
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    if text.startswith("\ufeff"):
        text = text[1:]
    # Only \n ends a line (str.splitlines would also split at \f, \x1c, U+2028 ...
    # and put line numbers out of step with editors).
    return [line[:-1] if line.endswith("\r") else line for line in text.split("\n")]


def at(path: str, lineno: int) -> str:
    return f"{path}:{lineno}"


def parse_float(tok: str, where: str, what: str) -> float:
    """A finite decimal number; nan and inf are refused (they poison every sum)."""
    try:
        value = float(tok)
    except ValueError:
        raise ModelError(where, f"{what} '{tok}' is not a number") from None
    if not math.isfinite(value):
        raise ModelError(where, f"{what} is '{tok}': nan and inf are not allowed")
    return value


def parse_floats(toks: List[str], where: str, what: str) -> Tuple[float, ...]:
    return tuple(parse_float(t, where, what) for t in toks)


def parse_index(tok: str, where: str, what: str) -> int:
    """A non-negative decimal integer (an index as written in the file)."""
    if not tok.isascii() or not tok.isdigit():
        raise ModelError(where, f"{what} '{tok}' is not a non-negative integer")
    return int(tok)


def check_name(name: str, where: str, what: str) -> str:
    if not NAME_RE.fullmatch(name):
        raise ModelError(where, f"bad {what} name '{name}': {NAME_RULE}")
    return name


def name_from_path(path: str) -> str:
    """A valid model name from the file name: 'my-head.obj' -> 'my_head'."""
    stem = os.path.splitext(os.path.basename(path))[0]
    name = re.sub(r"[^A-Za-z0-9_]", "_", stem)
    if not name or not name[0].isalpha():
        name = "m" + name
    return name[:16]
