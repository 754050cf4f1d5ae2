"""The checks of a workflow config that :mod:`shaperep.harness.plan` runs before any job: every
method key runs a registered method (:func:`check_methods`); collections, ``mse_vs_k``, the
gallop and ``paper`` agree with the meshes, methods and k (:func:`check_plan`); and (issue 18,
:func:`check_cross_references`) every mesh spec names something that exists, and every view
names configured meshes:

- mesh sources (``meshes``, collections, ``sensitivity.meshes``), the gallop's poses and the
  invariance view's poses: a ``procedural:`` spec that parses, a registry name, or an existing
  mesh file — and never a file under ``results/``, where the workflow writes (an input there
  could be overwritten by an output);
- ``invariance.poses``: each key a configured mesh (a pose of a mesh that is not run would
  silently never be used), ``invariance.k`` within the registry's vertex count of each mesh.

The config is read with the defaults of its schema (:func:`schema_defaults`). Each problem is
one :class:`~shaperep.harness.plan.PlanError` line naming the config key,
raised through the ``error`` callable the plan passes in (so this module does not import the
plan). Figure panels and the sweep are checked by :mod:`~shaperep.harness.panels` and
:mod:`~shaperep.harness.sweep`.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from shaperep.errors import ShapeRepError
from shaperep.geometry import catalog, procedural
from shaperep.geometry.readers import MESH_EXTENSIONS
from shaperep.geometry.sources import PROCEDURAL_PREFIX

SCHEMA = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "config.schema.yaml"
"""The config schema of the checkout (its ``default:`` values are the config's defaults)."""
OUTPUT_FOLDER = "results"
"""Where the workflow writes (relative to the working directory, as in the Snakefile)."""


def with_defaults(config: Mapping[str, Any], schema: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of ``config`` with the schema's ``default:`` values filled in, in every object
    the config has (as Snakemake's ``validate`` does, and also inside the entries of a
    mapping whose values share one schema — ``meshes.NAME``, ``collections.NAME`` — and
    through ``$ref``; an absent optional section stays absent unless the schema gives it a
    default)."""
    definitions = schema.get("definitions", {})

    def resolve(node: Mapping[str, Any]) -> Mapping[str, Any]:
        ref = node.get("$ref", "")
        return definitions[ref.rsplit("/", 1)[1]] if ref.startswith("#/definitions/") else node

    def fill(instance: dict, node: Mapping[str, Any]) -> None:
        node = resolve(node)
        properties = node.get("properties", {})
        for key, sub in properties.items():
            sub = resolve(sub)
            if key not in instance and "default" in sub:
                instance[key] = copy.deepcopy(sub["default"])
            if isinstance(instance.get(key), dict):
                fill(instance[key], sub)
        entries = node.get("additionalProperties")
        if isinstance(entries, dict):
            for key, value in instance.items():
                if key not in properties and isinstance(value, dict):
                    fill(value, entries)

    out = copy.deepcopy(dict(config))
    fill(out, schema)
    return out


def schema_defaults(config: Mapping[str, Any]) -> dict[str, Any]:
    """``config`` with the defaults of the checkout's schema (:data:`SCHEMA`)."""
    import yaml

    return with_defaults(config, yaml.safe_load(SCHEMA.read_text()))


def spec_problem(spec: str) -> str | None:
    """Why a mesh spec cannot be loaded (without loading it), or None."""
    if spec.startswith(PROCEDURAL_PREFIX):
        try:
            procedural.parse(spec[len(PROCEDURAL_PREFIX):])
        except ShapeRepError as exc:
            return str(exc)
        return None
    if spec in catalog.registry_names() and Path(spec).suffix.lower() not in MESH_EXTENSIONS:
        return None
    if not os.path.lexists(spec):
        what = "a mesh file that does not exist" if Path(spec).suffix.lower() in \
            MESH_EXTENSIONS else "not a registry name, a procedural spec or a mesh file"
        return f"{spec!r} is {what} (see `shaperep meshes`)"
    inside = Path(os.path.realpath(spec))
    results = Path(os.path.realpath(OUTPUT_FOLDER))
    if inside.is_relative_to(results):
        return (f"{spec!r} is inside {OUTPUT_FOLDER}/, where the workflow writes its outputs "
                "(it could be overwritten); move the mesh elsewhere")
    return None


def check_cross_references(config: Mapping[str, Any], meshes: Mapping[str, Mapping],
                           all_meshes: Mapping[str, Mapping],
                           error: Callable[[str], Exception]) -> None:
    """Raise ``error(message)`` for the first config name that does not resolve."""
    sections = {key: "meshes" if key in meshes else "collections" if entry.get("collection")
                else "sensitivity.meshes" for key, entry in all_meshes.items()}
    for key, entry in all_meshes.items():
        problem = spec_problem(str(entry["source"]))
        if problem:
            where = (f"collections.{entry['collection']}" if sections[key] == "collections"
                     else f"{sections[key]}.{key}.source")
            raise error(f"{where}: {problem}")
    for i, pose in enumerate((config.get("gallop") or {}).get("poses", [])):
        problem = spec_problem(str(pose))
        if problem:
            raise error(f"gallop.poses[{i}]: {problem}")
    invariance = config.get("invariance") or {}
    for key, pose in (invariance.get("poses") or {}).items():
        if key not in meshes:
            raise error(f"invariance.poses: {key!r} is not in meshes ({', '.join(meshes)}); "
                        "the invariance view runs on the configured meshes only")
        problem = spec_problem(str(pose))
        if problem:
            raise error(f"invariance.poses.{key}: {problem}")
    k = invariance.get("k")
    for key, entry in meshes.items():
        known = catalog.registry().get(str(entry["source"]))
        if k is not None and known is not None and int(k) > known.vertices:
            raise error(f"invariance.k = {k} exceeds the {known.vertices} vertices of "
                        f"meshes.{key} ({entry['source']})")


def check_methods(plan: Any, error: Callable[[str], Exception]) -> None:
    """Every method key (``methods``, ``sensitivity.methods``) runs a registered method."""
    from shaperep import registry

    known = registry.names()
    variants = (plan.config.get("sensitivity") or {}).get("methods", {})
    for section, entries in (("methods", plan.methods), ("sensitivity.methods", variants)):
        for key, entry in entries.items():
            name = entry.get("method", key)
            if name not in known:
                what = "does not name a registered method" if "method" in entry else \
                    "is not a registered method; a variant must say which one it runs " \
                    "(method: NAME)"
                raise error(f"{section}.{key}: {name!r} {what} (known: {', '.join(known)}; "
                            "see `shaperep methods`)")


def check_plan(plan: Any, error: Callable[[str], Exception]) -> None:
    """The collections, ``mse_vs_k``, the gallop and ``paper`` against the plan's meshes,
    methods and k."""
    for name in plan.collections:
        for method in plan.collection_methods(name):
            if method not in plan.methods:
                raise error(f"collections.{name}.methods: {method!r} is not in methods")
        clash = set(plan.collection_members(name)) & set(plan.meshes)
        if clash:
            raise error(f"collections.{name}: mesh keys {sorted(clash)} clash with meshes")
    for mesh, method in plan.collection_pairs():
        plan.request(mesh, method)
    for mesh in plan.meshes:
        too_big = [k for k in plan.mse_vs_k(mesh) if k > plan.k_of(mesh)]
        if too_big:
            where = f"meshes.{mesh}.mse_vs_k" if "mse_vs_k" in plan.meshes[mesh] \
                else "mse_vs_k"
            raise error(f"{where}: {too_big} exceed meshes.{mesh}.k = {plan.k_of(mesh)} "
                        f"(give {mesh} its own mse_vs_k)")
    _check_gallop(plan, error)
    _check_paper(plan, error)


def _check_gallop(plan: Any, error: Callable[[str], Exception]) -> None:
    gallop = plan.gallop
    if not gallop:
        return
    ref = gallop["reference"]
    if ref not in plan.meshes:
        raise error(f"gallop.reference: {ref!r} is not in meshes")
    for method in gallop["methods"]:
        if method not in plan.methods:
            raise error(f"gallop.methods: {method!r} is not in methods")
    if int(gallop["k"]) > plan.k_of(ref):
        raise error(f"gallop.k = {gallop['k']} exceeds meshes.{ref}.k = {plan.k_of(ref)}")
    missing = [s for s in gallop["show"] if s not in gallop["poses"]]
    if missing:
        raise error(f"gallop.show: {missing} are not in gallop.poses")


def _check_paper(plan: Any, error: Callable[[str], Exception]) -> None:
    for i, entry in enumerate(plan.paper):
        where = f"paper[{i}]"
        mesh, method = entry["mesh"], entry["method"]
        if mesh == "gallop":
            if not plan.gallop:
                raise error(f"{where}: mesh 'gallop' needs a gallop section")
            if method not in plan.gallop["methods"]:
                raise error(f"{where}: {method!r} is not in gallop.methods")
            k = int(plan.gallop["k"])
            if int(entry["k"]) != k:
                raise error(f"{where}: k = {entry['k']} but gallop.k = {k}")
            continue
        if mesh not in plan.meshes:
            raise error(f"{where}: mesh {mesh!r} is not in meshes ({', '.join(plan.meshes)})")
        if method not in plan.methods:
            raise error(f"{where}: method {method!r} is not in methods "
                        f"({', '.join(plan.methods)})")
        if int(entry["k"]) != plan.k_of(mesh):
            raise error(f"{where}: k = {entry['k']} but meshes.{mesh}.k = {plan.k_of(mesh)} "
                        "(the paper's numbers are at the mesh's k)")
    for key, target in plan.beside_paper.items():
        for name in (key, target):
            if name not in plan.methods:
                raise error(f"beside_paper: {name!r} is not in methods")
