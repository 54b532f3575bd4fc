"""A minimal TOML writer for the data the toolbox writes (tables of numbers,
lists of numbers, lists of lists and strings). Reading uses ``tomllib``."""

from __future__ import annotations

import json
import math

__all__ = ["dumps"]


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write the non-finite number {v}")
        return repr(v)
    if isinstance(v, str):
        if any(ord(ch) < 0x20 and ch not in "\t" or ord(ch) == 0x7F for ch in v):
            raise ValueError(f"string {v!r} holds control characters")
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def _key(k: str) -> str:
    if k and all(ch.isascii() and (ch.isalnum() or ch in "_-") for ch in k):
        return k
    return _value(k)


def dumps(doc: dict, header: str | None = None) -> str:
    """TOML text for ``doc``; ``header`` lines are written as ``#`` comments.

    Parameters
    ----------
    doc : dict
        Keys to booleans, integers, finite floats, strings, lists of these (nested lists
        too) or sub-tables (dicts, written as ``[a.b]`` sections). Floats keep ``repr``
        precision, so reading the text back with ``tomllib`` gives the same numbers.
    header : str, optional
        Comment lines written first (one ``#`` line per line of the text).

    Returns
    -------
    str
        The TOML text, newline-terminated.

    Raises
    ------
    ValueError
        A non-finite number, or a string holding control characters (other than tab).
    TypeError
        A value of another type.

    Examples
    --------
    >>> doc = {"plant": {"num": [4.52e9], "den": [1.0, 577.0, 2.68e5, 6.28e7, 4.93e9]},
    ...        "effects": {"time_delay": {"tau_s": 0.004}}}
    >>> print(dumps(doc, header="written by rths-design"), end="")
    # written by rths-design
    <BLANKLINE>
    [plant]
    num = [4520000000.0]
    den = [1.0, 577.0, 268000.0, 62800000.0, 4930000000.0]
    <BLANKLINE>
    [effects.time_delay]
    tau_s = 0.004
    >>> import tomllib
    >>> tomllib.loads(dumps(doc)) == doc
    True
    """
    lines: list[str] = []
    if header:
        lines += [f"# {line}".rstrip() for line in header.splitlines()]

    def emit(table: dict, path: list[str]):
        scalars = [(k, v) for k, v in table.items() if not isinstance(v, dict)]
        subtables = [(k, v) for k, v in table.items() if isinstance(v, dict)]
        if path and (scalars or not subtables):
            if lines:
                lines.append("")
            lines.append("[" + ".".join(_key(p) for p in path) + "]")
        for k, v in scalars:
            lines.append(f"{_key(k)} = {_value(v)}")
        for k, v in subtables:
            emit(v, path + [k])

    emit(doc, [])
    return "\n".join(lines) + "\n"
