"""Lazy package exports (PEP 562): a package's public names imported from their submodule on
first use.

A workflow job imports one submodule of :mod:`wavetime.pipeline` or :mod:`wavetime.stats`
and calls one step; importing every submodule of the package (numba kernels, statsmodels,
the figure code) on the way cost each job 0.5-1 s of CPU it never used
(``benchmarks/README.md``, "Job start-up"). The package's ``if TYPE_CHECKING:`` imports
give the type checker the same names.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any


def lazy_exports(
    package: str, exports: Mapping[str, Sequence[str]]
) -> tuple[list[str], Callable[[str], Any], Callable[[], list[str]]]:
    """``(__all__, __getattr__, __dir__)`` of a package whose names load on first use.

    Parameters
    ----------
    package
        The package's ``__name__``.
    exports
        ``{submodule: [public names it defines]}`` (submodule relative to the package).
    """
    where = {name: mod for mod, names in exports.items() for name in names}

    def __getattr__(name: str) -> Any:
        mod = where.get(name)
        if mod is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{mod}", package), name)
        setattr(sys.modules[package], name, value)  # the next look-up is a plain attribute
        return value

    def __dir__() -> list[str]:
        return sorted({*vars(sys.modules[package]), *where})

    return list(where), __getattr__, __dir__
