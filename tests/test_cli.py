"""The command line: listing, scoring, writing bases, and one-line errors for user mistakes."""

import json
import subprocess
import sys

import numpy as np
import pytest

from shaperep.harness.rows import SCORE_COLUMNS, ordered_columns
from shaperep.spectral.basis import Eigenbasis


def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", "shaperep", *args], capture_output=True,
                          text=True, timeout=300)
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc


def test_methods_lists_the_registry_with_parameters_and_properties():
    from shaperep import registry

    listed = json.loads(run("methods", "--json").stdout)
    assert [m["name"] for m in listed] == registry.names()
    interp = next(m for m in listed if m["name"] == "interpolated")
    alpha = next(p for p in interp["parameters"] if p["name"] == "alpha")
    assert alpha["range"] == [0.0, 1.0]
    assert "equals lbo at alpha = 0" in interp["properties"]
    assert interp["origin"] == "methods/interpolated.py"


def test_mse_json_is_one_score_row():
    out = json.loads(run("mse", "procedural:bumpy-sphere:3", "--method", "lbo", "--k", "20",
                         "--json").stdout)
    assert list(out) == [*ordered_columns([*SCORE_COLUMNS, "p_mass"]), "alpha_samples"]
    assert out["p_mass"] == "voronoi" and out["status"] == "ok" and out["reason"] == ""
    assert out["n_vertices"] == 642 and out["k"] == 20 and out["mse"] > 0
    assert out["solver"] == "ldlt" and out["residual"] < 1e-8
    assert out["scipy"] and out["libigl"] and out["platform"]


def test_mse_alpha_auto_reports_samples():
    proc = run("mse", "procedural:bumpy-sphere:2", "--method", "interpolated", "--k", "15",
               "--alpha", "auto", "--json")
    out = json.loads(proc.stdout)
    assert 0.0 <= out["alpha"] <= 1.0
    assert len(out["alpha_samples"]) >= 6
    assert out["mse"] == pytest.approx(min(s["mse"] for s in out["alpha_samples"]), rel=1e-9)
    assert proc.stderr == ""  # not a terminal: no progress lines


@pytest.mark.parametrize("name", ["b.npz", "b.NPZ", "basis", "b.tmp.out"])
def test_basis_writes_exactly_the_named_file(tmp_path, name):
    target = tmp_path / name
    run("basis", "procedural:bumpy-sphere:3", "--method", "interpolated", "--k", "12",
        "--alpha", "0.3", "--out", str(target))
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]  # no stray temporary file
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
         "has no α parameter"),
        (["mse", "procedural:bumpy-sphere:1", "--method", "lbo", "--k", "5", "--solver",
          "fastest"], "unknown eigen solver 'fastest'"),
        (["mse", "procedural:bumpy-sphere:1", "--method", "interpolated", "--k", "5",
          "--alpha", "auto", "--param", "alpha=0.3"], "--param alpha=0.3 and --alpha auto"),
        (["mse", "procedural:bumpy-sphere:1", "--method", "lbo", "--k", "5", "--param",
          "mass=full", "--param", "mass=voronoi"], "--param mass given twice"),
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


def test_help_documents_every_option():
    """Each command's help lists each of its options (and nothing crashes)."""
    from shaperep.cli import build_parser

    parser = build_parser()
    commands = parser._subparsers._group_actions[0].choices
    for command, sub in commands.items():
        if command == "regression":
            assert "check-paper" in run(command, "--help").stdout
            continue
        text = run(command, "--help").stdout
        for action in sub._actions:
            for option in action.option_strings:
                assert option in text, f"{command}: {option} missing from --help"


def test_top_level_help_describes_the_tool_in_whole_sentences():
    """``shaperep --help`` opens with what the tool does (not a clipped line of a module
    docstring, as it once did: "The command line's parser: every command, ... (the")."""
    text = run("--help").stdout
    assert "eigenfunctions of a Laplacian" in text and "COMMAND --help" in text
    paragraph = text.split("\n\n")[1]
    assert paragraph.rstrip().endswith(".") and paragraph.count("(") == paragraph.count(")")
