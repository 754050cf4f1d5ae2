"""Metric plug-ins: every module in this folder defines one ``METHOD``; found by a folder scan.

To add a metric, drop a file here (see README, "Adding a metric"); nothing else changes.
"""

from __future__ import annotations

import importlib
import pkgutil
from functools import cache

from shaperep.errors import MethodError
from shaperep.method import Method


@cache
def registry() -> dict[str, Method]:
    """All discovered methods by name, in module order."""
    found: dict[str, Method] = {}
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        method = getattr(module, "METHOD", None)
        if not isinstance(method, Method):
            raise MethodError(f"methods/{info.name}.py does not define METHOD = Method(...)")
        if method.name in found:
            raise MethodError(f"two modules define the method name {method.name!r}")
        found[method.name] = method
    return found


def get(name: str) -> Method:
    """The method called ``name``; a clear error lists the known ones."""
    methods = registry()
    if name not in methods:
        raise MethodError(f"unknown method {name!r}; known: {', '.join(methods)}")
    return methods[name]
