"""Atomic outputs and SIGTERM (shaperep.io): one mechanism — the signal becomes
SystemExit(143), the exception unwinds, ``atomic_path``'s ``finally`` removes the temporary
file; a handler someone else installed is left alone."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

from shaperep import io

SCRIPT = """
import os, signal, sys, time
from pathlib import Path
from shaperep.io import atomic_path
target = Path(sys.argv[1])
with atomic_path(target) as tmp:
    tmp.write_text("half a table")
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(10)  # the signal ends the process before this returns
print("not reached")
"""


def test_sigterm_inside_a_write_leaves_neither_target_nor_temporary_file(tmp_path):
    script = tmp_path / "write.py"
    script.write_text(SCRIPT)
    out = tmp_path / "out"
    out.mkdir()
    proc = subprocess.run([sys.executable, str(script), str(out / "table.csv")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == io.SIGTERM_EXIT == 143
    assert "not reached" not in proc.stdout and not proc.stderr  # a clean exit, no traceback
    assert list(out.iterdir()) == []


def test_a_handler_installed_by_someone_else_is_kept(tmp_path):
    code = textwrap.dedent(f"""
        import signal
        from shaperep.io import write_text
        mine = lambda signum, frame: None
        signal.signal(signal.SIGTERM, mine)
        write_text({str(tmp_path / 'a.txt')!r}, "x")
        print(signal.getsignal(signal.SIGTERM) is mine)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "True"


def test_an_exception_inside_a_write_removes_the_temporary_file(tmp_path):
    with pytest.raises(RuntimeError), io.atomic_path(tmp_path / "t.csv") as tmp:
        tmp.write_text("partial")
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []


ROW_CASES = {
    "mixed dtypes": [
        {"float": 1.5, "text": "x,y", "none": None, "flag": True, "f64": 0.1234567890123,
         "int_or_none": 3, "params": {"alpha": 0.4}, "i64": 5, "nan": float("nan"),
         "quote": 'say "hi"', "f32": 0.5, "np_bool": True},
        {"float": None, "text": 2.0, "none": None, "flag": None, "f64": 1e-20,
         "int_or_none": None, "params": {}, "i64": 7, "nan": 1.0, "quote": "",
         "f32": float("nan"), "np_bool": False}],
    "ints, bools, int+float": [{"a": 12345678901, "b": True, "c": 1, "d": 2.5},
                               {"a": 2, "b": False, "c": 1.0, "d": -0.0}],
    "no rows": [],
}


@pytest.mark.parametrize("case", sorted(ROW_CASES))
def test_write_rows_writes_what_pandas_writes_byte_for_byte(case, tmp_path):
    """io.write_rows (no pandas import in a job) against write_csv(pandas.DataFrame(rows)):
    the same bytes for every dtype pandas infers (float64 with missing values, int64, bool,
    object), NumPy scalars included."""
    import numpy as np
    import pandas as pd

    rows = [dict(r) for r in ROW_CASES[case]]
    for r in rows:  # NumPy scalars where a job has them
        for key, cast in (("i64", np.int64), ("f32", np.float32), ("np_bool", np.bool_),
                          ("f64", np.float64)):
            if key in r and r[key] is not None:
                r[key] = cast(r[key])
    columns = list(dict.fromkeys(c for r in rows for c in r)) or ["mesh", "mse"]
    io.write_rows(rows, columns, tmp_path / "ours.csv")
    io.write_csv(pd.DataFrame(rows, columns=columns), tmp_path / "pandas.csv")
    assert (tmp_path / "ours.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
