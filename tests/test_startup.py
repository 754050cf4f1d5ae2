"""Start-up stays light (issue 19): ``shaperep --help`` and ``shaperep methods`` import neither
NumPy, SciPy, libigl nor any method's own dependencies, and what makes that so stays correct.

The timings themselves are machine- and load-dependent; benchmarks/bench_startup.py measures
them (docs/performance.md, "Start-up"). Here: which modules a command imports, counted in a
fresh interpreter.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from shaperep import cli, lazy, registry

HEAVY = ("numpy", "scipy", "igl", "robust_laplacian", "threadpoolctl", "matplotlib", "pandas",
         "snakemake")


def _imported_after(argv: list[str]) -> set[str]:
    code = ("import contextlib, io, json, sys\n"
            "from shaperep import cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    cli.main({argv!r})\n"
            "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    return set(json.loads(out.stdout))


@pytest.mark.parametrize("argv", [["methods"], ["methods", "--json"]])
def test_listing_methods_imports_no_heavy_dependency(argv):
    assert not _imported_after(argv) & set(HEAVY)


def test_help_imports_neither_numpy_nor_the_numerical_layers():
    code = ("import sys, contextlib, io\nfrom shaperep import cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    try:\n        cli.main(['--help'])\n    except SystemExit:\n        pass\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('numpy', 'scipy', 'igl') or m.startswith(('shaperep.geometry', "
            "'shaperep.spectral', 'shaperep.fitting'))))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=120)
    assert out.stdout.strip() == "[]", out.stdout


JOB = """
import json, sys, tempfile
from pathlib import Path
from shaperep.harness.jobs import evaluate_job, prepare_mesh
from shaperep.harness.request import RunRequest
folder = Path(tempfile.mkdtemp())
prepare_mesh("procedural:bumpy-sphere:2", folder / "mesh.npz", "sphere")
request = RunRequest.create("procedural:bumpy-sphere:2", "lbo", 20, mesh_label="sphere")
out = {"basis": str(folder / "basis.npz"), "score": str(folder / "score.csv"),
       "rd": str(folder / "rd.csv")}
evaluate_job(request.to_dict(), folder / "mesh.npz", out, [10], ["metric"], ["area"],
             {"rd": {"bits": [8], "band": 16}})
assert len(Path(out["score"]).read_text().splitlines()) == 3  # header, k = 10 and 20
print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))
"""


def test_an_evaluate_job_writes_its_tables_without_pandas_or_matplotlib():
    """A (mesh, method) job of the workflow (basis, score rows, rate–distortion rows) writes
    its CSVs with io.write_rows: pandas' ≈ 0.5 s import is not in every job's start-up."""
    out = subprocess.run([sys.executable, "-c", JOB], capture_output=True, text=True,
                         check=True, timeout=120)
    assert not set(json.loads(out.stdout.splitlines()[-1])) & {"pandas", "matplotlib"}


def test_a_command_that_parses_a_choice_reads_the_real_names(capsys):
    from shaperep import cli
    from shaperep.spectral.projection import MEASURES

    assert list(cli.MEASURES) == list(MEASURES) and "area" in cli.MEASURES
    with pytest.raises(SystemExit):
        cli.build_parser().parse_args(["mse", "m.off", "--method", "lbo", "--k", "3",
                                       "--measure", "nope"])
    assert "invalid choice: 'nope' (choose from 'area', 'frobenius'" in capsys.readouterr().err


def test_fragments_partition_choices_are_the_partition_methods():
    from shaperep.fitting.partition import PARTITION_METHODS

    params = {p.name: p for p in registry.get("fragments").parameters}
    assert params["partition"].choices == PARTITION_METHODS


def test_lazy_module_imports_at_first_attribute_access():
    assert lazy.module("json") is json  # already imported: the real module itself
    code = ("import sys\nfrom shaperep import lazy\n"
            "m = lazy.module('xml.dom.minidom')\n"
            "before = 'xml.dom.minidom' in sys.modules\n"
            "tag = m.parseString('<a/>').documentElement.tagName\n"
            "print(before, tag, 'xml.dom.minidom' in sys.modules,\n"
            "      m.Document is sys.modules['xml.dom.minidom'].Document, repr(m)[:12])\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=60)
    assert out.stdout.split() == ["False", "a", "True", "True", "<lazy", "module"]


DEFERRED = """
import json, sys
from shaperep import cli
cli.defer_numpy_extras()
import scipy.sparse, scipy.sparse.linalg, scipy.linalg
untouched = [m for m in ("numpy.f2py.crackfortran", "numpy.testing._private.utils",
                         "numpy.ma.core", "numpy.polynomial.polynomial") if m in sys.modules]
import numpy
numpy.testing.assert_allclose([1.0], [1.0 + 1e-12])
from numpy.polynomial import Polynomial
masked = numpy.ma.masked_array([1, 2], [0, 1])
print(json.dumps({"untouched": untouched, "masked": int(masked.sum()),
                  "poly": float(Polynomial([1, 2])(3.0)),
                  "f2py": numpy.f2py.get_include().endswith("src")}))
"""


def test_the_commands_defer_numpys_unused_submodules_and_they_still_work():
    """The command's process (cli.entry) makes numpy.f2py, numpy.testing, numpy.ma and
    numpy.polynomial lazy: importing SciPy executes none of them, and each works when used."""
    out = subprocess.run([sys.executable, "-c", DEFERRED], capture_output=True, text=True,
                         check=True, timeout=120)
    assert json.loads(out.stdout) == {"untouched": [], "masked": 1, "poly": 7.0, "f2py": True}


def test_entry_defers_only_for_commands_that_import_scipy(monkeypatch):
    calls = []
    monkeypatch.setattr("shaperep.cli.defer_numpy_extras", lambda: calls.append(1))
    monkeypatch.setattr("shaperep.cli.main", lambda: 0)
    monkeypatch.setattr("gc.freeze", lambda: None)  # (not in the test process)
    for argv, expected in ((["basis", "m.obj"], 1), (["methods"], 0), (["basis", "--help"], 0),
                           ([], 0)):
        calls.clear()
        monkeypatch.setattr(sys, "argv", ["shaperep", *argv])
        with pytest.raises(SystemExit):
            cli.entry()
        assert len(calls) == expected, argv
