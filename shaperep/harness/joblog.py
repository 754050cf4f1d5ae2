"""One workflow job's log: logging, stdout and stderr go to the job's log file, and a user
error ends the job with one line (in the log and on the job's stderr), never a traceback."""

from __future__ import annotations

import contextlib
import logging
import sys
from collections.abc import Iterator
from pathlib import Path

from shaperep.errors import ShapeRepError

log = logging.getLogger("shaperep.jobs")


@contextlib.contextmanager
def job_log(path: str | Path | None) -> Iterator[logging.Logger]:
    """Send logging, stdout and stderr of one job to its log file (or leave them alone).

    A :class:`~shaperep.errors.ShapeRepError` (bad mesh, bad parameter, solver failure) and an
    ``OSError`` (a path problem) end the job with ``shaperep: error: …`` (one line) and exit
    status 1; Snakemake then names the failed rule. Anything else is a bug: its traceback goes
    to the log.
    """
    if path is None:
        yield log
        return
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w") as fh:
        handler = logging.StreamHandler(fh)
        handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
        root = logging.getLogger()
        root.addHandler(handler)
        root.setLevel(logging.INFO)
        old = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = fh
        try:
            yield log
        except (ShapeRepError, OSError) as exc:
            text = str(exc) if isinstance(exc, ShapeRepError) else f"{type(exc).__name__}: {exc}"
            message = f"shaperep: error: {' '.join(text.split())}"
            log.error(message)
            print(message, file=old[1], flush=True)
            raise SystemExit(1) from None
        except Exception:
            log.exception("job failed")
            raise
        finally:
            sys.stdout, sys.stderr = old
            root.removeHandler(handler)
