"""PEP 562 lazy names of a package face: each public name imported from its module on first use."""

from __future__ import annotations

import importlib

__all__ = ["lazy_names"]


def lazy_names(package: str, home: dict):
    """``(__getattr__, __dir__)`` of ``package`` whose names ``home`` maps to their submodules.

    Parameters
    ----------
    package : str
        The package's ``__name__``.
    home : dict
        Public name -> the submodule (relative to ``package``) that defines it.

    Examples
    --------
    >>> getattr_, dir_ = lazy_names("rths_design", {"InputError": "exceptions"})
    >>> getattr_("InputError").__name__, "InputError" in dir_()
    ('InputError', True)
    """
    import sys

    def __getattr__(name: str):
        if name in home:
            value = getattr(importlib.import_module(f".{home[name]}", package), name)
            setattr(sys.modules[package], name, value)
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def __dir__():
        return sorted(set(vars(sys.modules[package])) | set(home))

    return __getattr__, __dir__
