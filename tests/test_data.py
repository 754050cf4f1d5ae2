"""Registry data: sha256 verification of mirror files, the mirror → download fallback, and
clear errors naming the file and the mirror. The network is never touched (pooch is mocked)."""

from __future__ import annotations

import re
import shutil

import pytest

from shaperep.cli import main
from shaperep.errors import DataError
from shaperep.geometry import catalog as data

NAME = "horse_ref"


@pytest.fixture
def entry():
    return data.registry()[NAME]


@pytest.fixture
def no_network(monkeypatch):
    """Any download attempt fails the test."""
    import pooch

    def forbidden(*args, **kwargs):
        raise AssertionError("the network must not be used here")

    monkeypatch.setattr(pooch, "retrieve", forbidden)


def _mirror_with(tmp_path, entry, content: bytes):
    path = tmp_path / "mirror" / entry.file
    path.parent.mkdir(parents=True)
    path.write_bytes(content)
    return path


def test_registry_rows_are_complete():
    for e in data.registry().values():
        assert re.fullmatch(r"[0-9a-f]{64}", e.sha256), e.name
        assert e.url.startswith("https://") or not e.url
        assert e.file and e.scale > 0 and e.vertices > 0 and e.faces > 0


def test_registry_hashes_and_sizes_match_the_mirror(mirror):
    """Every registered file in the mirror has the registered sha256 and, read and validated,
    the registered vertex and face counts."""
    from shaperep.geometry.readers import read_mesh_file

    for e in data.registry().values():
        path = mirror / e.file
        assert data.sha256_of(path) == e.sha256, e.name
        vertices, faces = read_mesh_file(path)[:2]
        assert (len(vertices), len(faces)) == (e.vertices, e.faces), e.name


@pytest.mark.parametrize("allow", ["0", "1"])
def test_mismatched_mirror_file_is_refused_and_never_used(tmp_path, monkeypatch, entry,
                                                          no_network, allow):
    path = _mirror_with(tmp_path, entry, b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    monkeypatch.setenv(data.MIRROR_ENV, str(tmp_path / "mirror"))
    monkeypatch.setenv(data.DOWNLOAD_ENV, allow)  # even with downloads allowed: refused
    with pytest.raises(DataError, match="does not match the registry") as info:
        data.fetch_mesh(NAME)
    assert str(path) in str(info.value) and "refusing to use it" in str(info.value)


def test_one_flipped_byte_in_a_real_mirror_file_is_refused(tmp_path, monkeypatch, entry,
                                                           no_network, capsys, mirror):
    source = mirror / entry.file  # the configured mirror (SHAPEREP_MESH_DIR or the default)
    if not source.is_file():
        pytest.skip(f"{entry.file} is not in the mesh mirror {mirror}")
    target = tmp_path / "mirror" / entry.file
    target.parent.mkdir(parents=True)
    shutil.copy(source, target)
    raw = bytearray(target.read_bytes())
    raw[len(raw) // 2] ^= 0x01
    target.write_bytes(bytes(raw))
    monkeypatch.setenv(data.MIRROR_ENV, str(tmp_path / "mirror"))
    monkeypatch.setenv(data.DOWNLOAD_ENV, "0")
    assert main(["info", NAME]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("shaperep: error: ")
    assert str(target) in err[0] and "does not match the registry" in err[0]


def test_missing_mirror_file_without_download_names_file_and_mirror(tmp_path, monkeypatch,
                                                                    entry, no_network, capsys):
    mirror = tmp_path / "mirror"
    mirror.mkdir()
    monkeypatch.setenv(data.MIRROR_ENV, str(mirror))
    monkeypatch.setenv(data.DOWNLOAD_ENV, "0")
    with pytest.raises(DataError) as info:
        data.fetch_mesh(NAME)
    message = str(info.value)
    assert entry.file in message and str(mirror) in message and data.DOWNLOAD_ENV in message
    assert main(["mse", NAME, "--method", "lbo", "--k", "5"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and entry.file in err[0] and str(mirror) in err[0]


def test_mirror_set_means_no_download_unless_explicitly_allowed(tmp_path, monkeypatch,
                                                                no_network):
    monkeypatch.setenv(data.MIRROR_ENV, str(tmp_path))
    monkeypatch.delenv(data.DOWNLOAD_ENV, raising=False)
    assert not data.download_allowed()
    with pytest.raises(DataError, match="downloading is off"):
        data.fetch_mesh(NAME)


def test_no_mirror_and_download_off_is_a_clear_error(monkeypatch, entry, no_network):
    monkeypatch.delenv(data.MIRROR_ENV, raising=False)
    monkeypatch.setenv(data.DOWNLOAD_ENV, "0")
    with pytest.raises(DataError, match="needs a mirror") as info:
        data.fetch_mesh(NAME)
    assert entry.file in str(info.value)


def test_missing_mirror_file_falls_back_to_a_verified_download(tmp_path, monkeypatch, entry):
    import pooch

    calls = []
    downloaded = tmp_path / "cache" / "file.obj"
    downloaded.parent.mkdir()
    downloaded.write_text("v 0 0 0\n")

    def fake_retrieve(url, known_hash, fname, path, progressbar):
        calls.append((url, known_hash, path))
        return str(downloaded)

    monkeypatch.setattr(pooch, "retrieve", fake_retrieve)
    monkeypatch.setenv(data.MIRROR_ENV, str(tmp_path / "empty-mirror"))
    monkeypatch.setenv(data.DOWNLOAD_ENV, "1")
    monkeypatch.setenv(data.CACHE_ENV, str(tmp_path / "cache"))
    path, scale = data.fetch_mesh(NAME)
    assert path == downloaded and scale == entry.scale
    assert calls == [(entry.url, f"sha256:{entry.sha256}", str(tmp_path / "cache"))]


@pytest.mark.parametrize("failure, message", [
    (ValueError("SHA256 hash of downloaded file does not match"), "downloaded file refused"),
    (ConnectionError("network unreachable"), "failed"),
])
def test_download_failures_are_one_line_errors(tmp_path, monkeypatch, failure, message):
    import pooch

    def fake_retrieve(*args, **kwargs):
        raise failure

    monkeypatch.setattr(pooch, "retrieve", fake_retrieve)
    monkeypatch.delenv(data.MIRROR_ENV, raising=False)
    monkeypatch.setenv(data.DOWNLOAD_ENV, "1")
    monkeypatch.setenv(data.CACHE_ENV, str(tmp_path))
    with pytest.raises(DataError, match=message) as info:
        data.fetch_mesh(NAME)
    assert "\n" not in str(info.value)


def test_unknown_registry_name():
    with pytest.raises(DataError, match="unknown registry mesh"):
        data.fetch_mesh("no-such-mesh")
