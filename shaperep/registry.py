"""Where methods come from, in this order:

1. the repository's ``methods/`` folder, installed as the sub-package ``shaperep.methods``
   (every module not starting with ``_`` defines ``METHOD = Method(...)``);
2. folders named in ``SHAPEREP_METHOD_PATH`` (``os.pathsep``-separated): every ``*.py`` file
   there defining ``METHOD`` — a plug-in location for a metric that is not installed;
3. the entry-point group ``shaperep.methods`` of installed packages: each entry point names a
   :class:`~shaperep.method.Method` object (``name = "module:ATTRIBUTE"``), the way pytest and
   Snakemake find plug-ins, so a lab can ship its metric as its own pip package.

A name defined twice is an error naming both origins; so is a module that does not define a
``Method``. :func:`registry` caches its result for the process.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import pkgutil
import sys
from functools import cache
from importlib.metadata import entry_points
from pathlib import Path

from shaperep.errors import MethodError
from shaperep.method import Method

ENTRY_POINT_GROUP = "shaperep.methods"
PATH_ENV = "SHAPEREP_METHOD_PATH"
PACKAGE = "shaperep.methods"


def _builtin() -> list[tuple[str, object]]:
    package = importlib.import_module(PACKAGE)
    found = []
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"{PACKAGE}.{info.name}")
        found.append((f"methods/{info.name}.py", getattr(module, "METHOD", None)))
    return found


def _from_folders() -> list[tuple[str, object]]:
    found = []
    for folder in filter(None, os.environ.get(PATH_ENV, "").split(os.pathsep)):
        path = Path(folder)
        if not path.is_dir():
            raise MethodError(f"{PATH_ENV} names {folder!r}, which is not a folder")
        for file in sorted(path.glob("*.py")):
            if file.name.startswith("_"):
                continue
            name = f"shaperep_plugin_{file.stem}"
            spec = importlib.util.spec_from_file_location(name, file)
            if spec is None or spec.loader is None:
                raise MethodError(f"{file}: cannot be imported as a method plug-in")
            module = importlib.util.module_from_spec(spec)
            sys.modules[name] = module
            try:
                spec.loader.exec_module(module)
            except MethodError as exc:
                raise MethodError(f"{file}: {exc}") from None
            except Exception as exc:
                raise MethodError(f"{file}: import failed ({type(exc).__name__}: {exc})"
                                  ) from None
            found.append((str(file), getattr(module, "METHOD", None)))
    return found


def _from_entry_points() -> list[tuple[str, object]]:
    found = []
    for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
        origin = f"entry point {ep.name} = {ep.value}"
        try:
            found.append((origin, ep.load()))
        except MethodError as exc:
            raise MethodError(f"{origin}: {exc}") from None
        except Exception as exc:
            raise MethodError(f"{origin}: cannot be loaded ({type(exc).__name__}: {exc})"
                              ) from None
    return found


@cache
def _discover() -> tuple[dict[str, Method], dict[str, str]]:
    methods: dict[str, Method] = {}
    origins: dict[str, str] = {}
    for origin, method in [*_builtin(), *_from_folders(), *_from_entry_points()]:
        if not isinstance(method, Method):
            raise MethodError(f"{origin} does not define a Method (METHOD = Method(...))")
        if method.name in methods:
            raise MethodError(f"method name {method.name!r} is defined twice: by "
                              f"{origins[method.name]} and by {origin}")
        methods[method.name] = method
        origins[method.name] = origin
    return methods, origins


def registry() -> dict[str, Method]:
    """Every discovered method by name: built-in ones first (file order), then plug-ins."""
    return dict(_discover()[0])


def origin(name: str) -> str:
    """Where method ``name`` was found (a file or an entry point)."""
    get(name)
    return _discover()[1][name]


def get(name: str) -> Method:
    """The method called ``name``; a clear error lists the known ones."""
    methods = _discover()[0]
    if name not in methods:
        raise MethodError(f"unknown method {name!r}; known: {', '.join(methods)}")
    return methods[name]


def names() -> list[str]:
    return list(_discover()[0])


def clear_cache() -> None:
    """Forget discovered methods (tests that change ``SHAPEREP_METHOD_PATH``)."""
    _discover.cache_clear()
