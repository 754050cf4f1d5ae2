"""Atomic file output: write to a temporary file beside the target, then rename over it.

An interrupted job therefore never leaves a half-written table or basis under its final name,
and never a stray temporary file: the temporary file is removed by ``atomic_path``'s
``finally`` whenever the write does not complete — on an exception, on Ctrl-C
(``KeyboardInterrupt``) and on SIGTERM, which is turned into ``SystemExit(143)`` the same way
(one mechanism: the signal becomes an exception, the exception unwinds, ``finally`` cleans
up). That is the convention of the eigen engine's worker pool too
(:mod:`shaperep.spectral.engine.pool`: SIGTERM → ``SystemExit(128 + 15)``). A SIGTERM handler
installed by someone else (Snakemake, a caller) is left alone.

Outputs get the permissions a plain ``open()`` would give (0666 minus the user's umask), not
``mkstemp``'s 0600. The target is written exactly at the given path, whatever its suffix.
"""

from __future__ import annotations

import contextlib
import csv
import numbers
import os
import signal
import tempfile
import threading
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

#: Exit status of a process ended by SIGTERM through :func:`_sigterm_exits` (128 + 15).
SIGTERM_EXIT = 128 + signal.SIGTERM


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _raise_exit(signum: int, frame: Any) -> None:
    raise SystemExit(128 + signum)


def _sigterm_exits() -> None:
    """In the main thread, with SIGTERM at its default (the process would die without running
    any ``finally``), make SIGTERM raise ``SystemExit(143)`` instead."""
    if threading.current_thread() is not threading.main_thread():
        return
    if signal.getsignal(signal.SIGTERM) is signal.SIG_DFL:
        signal.signal(signal.SIGTERM, _raise_exit)


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename it onto ``target`` on success.

    The temporary file ends in ``.tmp``: writers that pick a format by suffix (numpy,
    matplotlib) must be given a file object or an explicit format (every writer here is).
    """
    target = Path(target)
    if target.is_dir():
        raise IsADirectoryError(f"{target}: is a directory, cannot write a file there")
    target.parent.mkdir(parents=True, exist_ok=True)
    _sigterm_exits()
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())
        os.replace(tmp_path, target)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()


def write_text(target: str | Path, text: str) -> None:
    with atomic_path(target) as tmp:
        tmp.write_text(text)


def markdown_cell(value: Any) -> str:
    """``value`` as the text of one Markdown table cell: ``\\``, ``|`` and the inline
    markup characters ``*_`[]<>`` are backslash-escaped and line breaks become spaces, so a
    label such as ``"a|b"`` stays one cell. Every ``.md`` table we write goes through it."""
    text = " ".join(str(value).split())
    return "".join(f"\\{c}" if c in _MARKDOWN_SPECIAL else c for c in text)


_MARKDOWN_SPECIAL = frozenset("\\|*_`[]<>")


def markdown_table(header: list[str], rows: list[list[Any]]) -> str:
    """A Markdown table (header, separator, one line per row) with every cell escaped by
    :func:`markdown_cell`."""
    lines = ["| " + " | ".join(markdown_cell(h) for h in header) + " |",
             "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(markdown_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def write_csv(frame: Any, target: str | Path) -> None:
    """A pandas DataFrame as CSV (``%.10g`` floats, no index), atomically."""
    with atomic_path(target) as tmp:
        frame.to_csv(tmp, index=False, float_format="%.10g")


def _is_null(value: Any) -> bool:
    return value is None or (isinstance(value, numbers.Real) and value != value)  # NaN


def _column_cells(values: list[Any]) -> list[str]:
    """One column's cells as ``DataFrame.to_csv(float_format="%.10g")`` writes them: pandas
    infers a dtype per column — all numbers with a float or a missing value: float64, every
    value ``%.10g``; all integers: int64; anything else (booleans with a missing value,
    strings, mixtures): object, every value ``str()`` — and writes a missing value as an empty
    cell. (NumPy scalars are :mod:`numbers` too; ``numpy.bool_`` is not, as in pandas.)"""
    present = [v for v in values if not _is_null(v)]
    if present and all(isinstance(v, numbers.Real) and not isinstance(v, bool)
                       for v in present):
        if len(present) < len(values) or not all(isinstance(v, numbers.Integral)
                                                 for v in present):
            return ["" if _is_null(v) else f"{float(v):.10g}" for v in values]
        return [str(int(v)) for v in values]
    return ["" if _is_null(v) else str(v) for v in values]


def write_rows(rows: Sequence[Mapping[str, Any]], columns: Sequence[str],
               target: str | Path) -> None:
    """Rows (dicts; a missing key is a missing value) as CSV, byte for byte what
    :func:`write_csv` writes for ``pandas.DataFrame(rows, columns=columns)``, atomically —
    without importing pandas (≈ 0.5 s of a small job's start-up, docs/performance.md)."""
    cells = [_column_cells([row.get(c) for row in rows]) for c in columns]
    with atomic_path(target) as tmp, open(tmp, "w", newline="") as fh:
        writer = csv.writer(fh, lineterminator="\n")
        writer.writerow(columns)
        writer.writerows(zip(*cells, strict=True))


def same_file(a: str | Path, b: str | Path) -> bool:
    """Whether two paths name one file: the same inode (a hard link, a symbolic link, or the
    same path spelled differently), or — for a path that does not exist yet — the same
    resolved path."""
    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)
    return (sa.st_dev, sa.st_ino) == (sb.st_dev, sb.st_ino)


def check_output(target: str | Path, inputs: Iterable[str | Path], *, ours: Callable[[Path],
                 bool] | None = None, kind: str = "shaperep output", force: bool = False,
                 option: str = "--force") -> None:
    """Refuse to write ``target`` when it is one of ``inputs`` (the same file by inode, a hard
    or symbolic link to it), or when it exists and ``ours(target)`` says it is not a
    ``kind`` file (unless ``force``; ``option`` names how to force it). One-line
    :class:`~shaperep.errors.ShapeRepError`."""
    from shaperep.errors import ShapeRepError

    target = Path(target)
    for source in inputs:
        if os.path.lexists(source) and same_file(target, source):
            how = ("a link to it" if os.path.islink(target) or os.path.islink(source)
                   else "the same file" if os.path.abspath(target) == os.path.abspath(source)
                   else "a hard link to it")
            raise ShapeRepError(f"{target}: the output would overwrite the input {source} "
                                f"({how}); choose another output path")
    if ours is None or force or not os.path.lexists(target) or target.is_dir():
        return
    if not ours(target):
        raise ShapeRepError(f"{target}: exists and is not a {kind}; refusing to overwrite "
                            f"it (give {option} to replace it, or choose another path)")


def npz_members(path: str | Path) -> set[str]:
    """The array names of an ``.npz`` file (empty if it is not one)."""
    import zipfile

    try:
        with zipfile.ZipFile(path) as z:
            return {name.removesuffix(".npy") for name in z.namelist()}
    except (OSError, zipfile.BadZipFile, ValueError):
        return set()
