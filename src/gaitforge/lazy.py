"""Lazy package exports (PEP 562): a package names its public objects and their home modules,
and each is imported on first access, so ``import gaitforge.plan`` (or a command's ``--help``)
does not pay for SciPy until something from it is used."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(package: str, homes: Mapping[str, str], namespace: dict[str, Any]
                 ) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:  # fmt: skip
    """``(__getattr__, __dir__, __all__)`` for ``package`` whose public names live in ``homes``
    (name → module); a name is imported from its module on first access and kept in ``namespace``
    (the package's ``globals()``); any other name is an :class:`AttributeError`."""

    def __getattr__(name: str) -> Any:
        home = homes.get(name)
        if home is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(home), name)
        namespace[name] = value
        return value

    def __dir__() -> list[str]:
        return sorted({*namespace, *homes})

    return __getattr__, __dir__, sorted(homes)
