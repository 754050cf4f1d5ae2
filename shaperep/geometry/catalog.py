"""Registry of real meshes: names, download URLs and sha256 hashes, a cache and a local mirror.

The registry is ``shaperep/data/meshes.csv`` (columns: name, file, url, sha256, scale, vertices,
faces). ``file`` is the path inside a mirror laid out like ``shared/meshes``; ``scale`` multiplies
the coordinates after reading (the CraGL gallop frames are 1.676881508× Sumner's units, so their
scale is 1/1.676881508).

Where a file comes from, in order:

1. ``SHAPEREP_MESH_DIR`` (a local mirror directory): the file there, if its sha256 matches.
   A mismatch is refused, never used.
2. The download cache (``SHAPEREP_CACHE_DIR``, default ``pooch.os_cache("shaperep")``), filled by
   ``pooch`` from the URL and checked against the sha256.

Downloading is allowed when ``SHAPEREP_ALLOW_DOWNLOAD=1``, and by default only when no mirror
is configured; with a mirror set and the file missing from it, the error names the file and the
mirror instead of touching the network.
"""

from __future__ import annotations

import csv
import hashlib
import os
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path

from shaperep.errors import DataError

MIRROR_ENV = "SHAPEREP_MESH_DIR"
CACHE_ENV = "SHAPEREP_CACHE_DIR"
DOWNLOAD_ENV = "SHAPEREP_ALLOW_DOWNLOAD"


@dataclass(frozen=True)
class RegistryEntry:
    """One registered mesh file."""

    name: str
    file: str
    url: str
    sha256: str
    scale: float
    vertices: int
    faces: int


@cache
def registry() -> dict[str, RegistryEntry]:
    """All registered meshes by name."""
    text = resources.files("shaperep").joinpath("data/meshes.csv").read_text()
    rows = csv.DictReader(text.splitlines())
    return {
        r["name"]: RegistryEntry(r["name"], r["file"], r["url"], r["sha256"].lower(),
                                 float(r["scale"]), int(r["vertices"]), int(r["faces"]))
        for r in rows
    }


def registry_names() -> list[str]:
    return list(registry())


def sha256_of(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


def download_allowed() -> bool:
    value = os.environ.get(DOWNLOAD_ENV)
    if value is None:
        return not os.environ.get(MIRROR_ENV)
    return value.strip().lower() in {"1", "true", "yes"}


def fetch_mesh(name: str) -> tuple[Path, float]:
    """Return the verified local path of registry mesh ``name`` and its coordinate scale."""
    try:
        entry = registry()[name]
    except KeyError:
        raise DataError(f"unknown registry mesh {name!r}") from None
    mirror = os.environ.get(MIRROR_ENV)
    if mirror:
        path = Path(mirror) / entry.file
        if path.is_file():
            actual = sha256_of(path)
            if actual != entry.sha256:
                raise DataError(
                    f"{path}: sha256 {actual[:12]}… does not match the registry's "
                    f"{entry.sha256[:12]}… for {name!r}; refusing to use it"
                )
            return path, entry.scale
        if not download_allowed():
            raise DataError(
                f"{name!r}: {entry.file} is not in the mirror {mirror} ({MIRROR_ENV}; looked for "
                f"{path}) and downloading is off (set {DOWNLOAD_ENV}=1 to allow it)"
            )
    elif not download_allowed():
        raise DataError(f"{name!r}: {entry.file} needs a mirror ({MIRROR_ENV}) or downloading "
                        f"({DOWNLOAD_ENV}=1), and neither is set")
    return _download(entry), entry.scale


def _download(entry: RegistryEntry) -> Path:
    import pooch

    if not entry.url:
        raise DataError(f"{entry.name!r} has no download URL; it is only available from a mirror")
    cache_dir = os.environ.get(CACHE_ENV) or pooch.os_cache("shaperep")
    try:
        local = pooch.retrieve(
            entry.url,
            known_hash=f"sha256:{entry.sha256}",
            fname=entry.file.replace("/", "__"),
            path=cache_dir,
            progressbar=False,
        )
    except ValueError as exc:  # pooch's hash mismatch
        raise DataError(f"{entry.name!r}: downloaded file refused: {exc}") from None
    except Exception as exc:
        raise DataError(f"{entry.name!r}: download from {entry.url} failed ({exc})") from None
    return Path(local)
