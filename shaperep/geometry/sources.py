"""Mesh specs: a file path, a registry name or a procedural shape → a validated :class:`Mesh`.

A spec is one of

- a file path (``.obj``, ``.off``, ``.ply``, ``.mat``; :mod:`shaperep.geometry.readers`),
- a registry name such as ``horse_ref`` (fetched and sha256-checked by
  :mod:`shaperep.geometry.catalog`),
- ``procedural:NAME[:LEVEL]`` such as ``procedural:barbell:3`` (built in code by
  :mod:`shaperep.geometry.procedural`).
"""

from __future__ import annotations

from pathlib import Path

from shaperep.errors import MeshError
from shaperep.geometry import catalog, procedural
from shaperep.geometry.mesh import Mesh, normalise
from shaperep.geometry.readers import MESH_EXTENSIONS, read_mesh_file
from shaperep.geometry.repairs import fill_holes
from shaperep.geometry.validation import validate

PROCEDURAL_PREFIX = "procedural:"


def load_mesh(
    spec: str | Path,
    *,
    close_holes: bool = False,
    normalisation: str = "none",
    components: str = "refuse",
) -> Mesh:
    """Load and validate a mesh from a file path, a registry name or a procedural spec.

    Parameters
    ----------
    spec : path to a mesh file, a registry name (``shaperep.catalog.registry_names()``), or
        ``procedural:NAME[:SIZE]`` (``shaperep.procedural.PROCEDURAL_SHAPES``).
    close_holes : fill boundary loops with fan triangles (see :func:`fill_holes`).
    normalisation : ``none`` (default: the file's own units), ``area`` or ``bbox``.
    components : ``refuse`` (default) or ``largest`` for meshes with several components.
    """
    spec_text = str(spec)
    scale = 1.0
    if spec_text.startswith(PROCEDURAL_PREFIX):
        vertices, faces = procedural.build(spec_text[len(PROCEDURAL_PREFIX):])
        name = procedural.slug(spec_text[len(PROCEDURAL_PREFIX):])
    elif Path(spec_text).suffix.lower() in MESH_EXTENSIONS or Path(spec_text).exists():
        vertices, faces = read_mesh_file(spec_text)
        name = Path(spec_text).stem
    elif spec_text in catalog.registry_names():
        path, scale = catalog.fetch_mesh(spec_text)
        vertices, faces = read_mesh_file(path)
        name = spec_text
    else:
        raise MeshError(
            f"{spec_text!r} is not a mesh file, a registry name or a procedural spec "
            "(see `shaperep meshes`)"
        )
    vertices, faces, notes = validate(vertices * scale, faces, label=spec_text,
                                      components=components)
    mesh = Mesh(vertices, faces, name=name, source=spec_text, notes=notes)
    if close_holes:
        mesh = fill_holes(mesh)
    return normalise(mesh, normalisation)

