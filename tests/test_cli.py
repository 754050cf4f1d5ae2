"""The command line: listing, scoring, writing bases, and one-line errors for user mistakes."""

import json
import subprocess
import sys

import numpy as np
import pytest

from shaperep.eigen import Eigenbasis


def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", "shaperep", *args], capture_output=True,
                          text=True, timeout=300)
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def test_methods_lists_five_with_parameters():
    listed = json.loads(run("methods", "--json").stdout)
    names = {m["name"] for m in listed}
    assert {"graph-laplacian", "lbo", "scale-invariant", "interpolated", "equi-affine"} <= names
    interp = next(m for m in listed if m["name"] == "interpolated")
    alpha = next(p for p in interp["parameters"] if p["name"] == "alpha")
    assert alpha["range"] == [0.0, 1.0]


def test_mse_json_has_the_documented_fields():
    out = json.loads(run("mse", "procedural:bumpy-sphere:3", "--method", "lbo", "--k", "20",
                         "--json").stdout)
    for key in ("mesh", "n_vertices", "method", "k", "alpha", "projection", "mse", "seconds"):
        assert key in out
    assert out["n_vertices"] == 642 and out["k"] == 20 and out["mse"] > 0


def test_mse_alpha_auto_reports_samples():
    out = json.loads(run("mse", "procedural:bumpy-sphere:2", "--method", "interpolated",
                         "--k", "15", "--alpha", "auto", "--json").stdout)
    assert 0.0 <= out["alpha"] <= 1.0
    assert len(out["alpha_samples"]) >= 6
    assert out["mse"] == pytest.approx(min(s["mse"] for s in out["alpha_samples"]), rel=1e-9)


def test_basis_writes_npz(tmp_path):
    target = tmp_path / "b.npz"
    run("basis", "procedural:bumpy-sphere:3", "--method", "interpolated", "--k", "12",
        "--alpha", "0.3", "--out", str(target))
    basis = Eigenbasis.load(target)
    assert basis.eigenvectors.shape == (642, 12) and basis.eigenvalues.shape == (12,)
    with np.load(target) as z:
        assert z["mass"].shape == (642,)
    gram = basis.eigenvectors.T @ (basis.mass @ basis.eigenvectors)
    assert np.abs(gram - np.eye(12)).max() < 1e-10


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["mse", "no/such/file.obj", "--method", "lbo", "--k", "5"], "no such file"),
        (["mse", "mesh.xyz", "--method", "lbo", "--k", "5"], "unknown mesh format"),
        (["mse", "procedural:bumpy-sphere:1", "--method", "nope", "--k", "5"], "unknown method"),
        (["mse", "procedural:bumpy-sphere:1", "--method", "lbo", "--k", "500"], "k = 500"),
        (["mse", "procedural:bumpy-sphere:1", "--method", "interpolated", "--k", "5",
          "--alpha", "1.5"], "outside [0.0, 1.0]"),
        (["mse", "procedural:bumpy-sphere:1", "--method", "lbo", "--k", "5", "--alpha", "0.5"],
         "no parameter 'alpha'"),
        (["mse", "procedural:teapot", "--method", "lbo", "--k", "5"], "unknown procedural"),
        (["mse", "procedural:bumpy-sphere:1", "--method", "lbo", "--k", "5", "--param",
          "mass=nope"], "mass must be one of"),
    ],
)
def test_user_errors_are_one_line(args, fragment, tmp_path):
    if args[1] == "mesh.xyz":
        (tmp_path / "mesh.xyz").write_text("1 2 3\n")
        args = [args[0], str(tmp_path / "mesh.xyz"), *args[2:]]
    proc = run(*args, check=False)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("shaperep: error:"), proc.stderr
    assert fragment in lines[0]


def test_help_on_every_command():
    for command in ("methods", "meshes", "info", "mse", "basis"):
        assert "usage" in run(command, "--help").stdout
