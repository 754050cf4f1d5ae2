"""The full paper run as a timed benchmark: a fresh clone, its own venv, Snakemake cold.

Run from the repository root (real meshes from the mirror; commits only — the clone is of HEAD):

    export SHAPEREP_MESH_DIR=../shared/meshes
    python benchmarks/bench_paper_run.py                    # config/paper.yaml, goal ≤ 3 min
    python benchmarks/bench_paper_run.py --configfile config/config.yaml   # everything

Steps, in a temporary directory:

1. ``git clone`` of this repository's HEAD (untimed besides its own line);
2. setup, timed apart: ``python3.11 -m venv .venv && .venv/bin/pip install -q -e .`` — the
   README's setup (``--no-setup`` uses this interpreter's environment instead);
3. **the timed run**: ``.venv/bin/snakemake --cores 2 --configfile CONFIG`` from an empty
   ``results/`` (cold: no basis, no mesh, no figure cached), wall time and the CPU time of
   every process it started (``getrusage(RUSAGE_CHILDREN)``);
4. ``shaperep regression check-paper`` on its ``paper_comparison.csv`` (``--subset`` for
   config/paper.yaml, whose methods are a subset of the golden file's);
5. per-rule job time from the run's ``benchmark:`` files and the 1-minute load average sampled
   every 5 s during the run (the machine is shared: a loaded run is slower, not wrong).

Prints a Markdown summary; ``--out`` gets it as JSON. The goal (issue 11): the paper's
reproduction in ≤ 3 min on 2 cores, tables unchanged within the golden tolerance.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
GOAL_S = 180.0


class LoadSampler(threading.Thread):
    """The 1-minute load average every ``period`` seconds until stopped."""

    def __init__(self, period: float = 5.0):
        super().__init__(daemon=True)
        self.period, self.samples = period, [os.getloadavg()[0]]
        self._stop_event = threading.Event()

    def run(self) -> None:
        while not self._stop_event.wait(self.period):
            self.samples.append(os.getloadavg()[0])

    def stop(self) -> list[float]:
        self._stop_event.set()
        self.join()
        self.samples.append(os.getloadavg()[0])
        return self.samples


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def setup(clone: Path, python: str) -> float:
    start = time.perf_counter()
    subprocess.run([python, "-m", "venv", ".venv"], cwd=clone, check=True)
    subprocess.run([".venv/bin/pip", "install", "-q", "-e", "."], cwd=clone, check=True)
    return time.perf_counter() - start


def rule_times(clone: Path) -> dict[str, dict[str, float]]:
    """{rule directory: {"jobs", "s", "cpu_s"}} from results/benchmarks/**.tsv."""
    totals: dict[str, dict[str, float]] = defaultdict(lambda: {"jobs": 0, "s": 0.0,
                                                               "cpu_s": 0.0})
    root = clone / "results" / "benchmarks"
    for path in sorted(root.rglob("*.tsv")):
        with path.open() as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))
        if not rows:
            continue
        group = path.relative_to(root).parts[0].removesuffix(".tsv")
        totals[group]["jobs"] += 1
        totals[group]["s"] += float(rows[-1]["s"])
        cpu = rows[-1].get("cpu_time", "")
        totals[group]["cpu_s"] += float(cpu) if cpu not in ("", "NA") else 0.0
    return dict(totals)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configfile", default="config/paper.yaml")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--python", default="python3.11", help="interpreter for the venv")
    parser.add_argument("--no-setup", action="store_true",
                        help="use this interpreter's environment instead of a fresh venv")
    parser.add_argument("--keep", action="store_true", help="keep the clone (its path printed)")
    parser.add_argument("--out", default=None, help="JSON summary file")
    args = parser.parse_args(argv)
    if "SHAPEREP_MESH_DIR" not in os.environ and not os.environ.get("SHAPEREP_ALLOW_DOWNLOAD"):
        parser.error("set SHAPEREP_MESH_DIR (a mesh mirror) or SHAPEREP_ALLOW_DOWNLOAD=1")
    if "SHAPEREP_MESH_DIR" in os.environ:  # relative to here; the run is in the clone
        os.environ["SHAPEREP_MESH_DIR"] = str(Path(os.environ["SHAPEREP_MESH_DIR"]).resolve())

    tmp = Path(tempfile.mkdtemp(prefix="paper-run-"))
    clone = tmp / "shaperep"
    try:
        subprocess.run(["git", "clone", "-q", str(REPO), str(clone)], check=True)
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=clone, check=True,
                              capture_output=True, text=True).stdout.strip()
        bindir = Path(sys.executable).parent
        setup_s = None
        if not args.no_setup:
            setup_s = setup(clone, args.python)
            bindir = clone / ".venv" / "bin"
        command = [str(bindir / "snakemake"), "--cores", str(args.cores), "--configfile",
                   args.configfile]
        sampler = LoadSampler()
        sampler.start()
        cpu0, start = children_cpu(), time.perf_counter()
        run = subprocess.run(command, cwd=clone, capture_output=True, text=True)
        wall, cpu = time.perf_counter() - start, children_cpu() - cpu0
        load = sampler.stop()
        if run.returncode != 0:
            print(run.stderr[-3000:], file=sys.stderr)
            print(f"snakemake failed (rc {run.returncode}) in {clone}", file=sys.stderr)
            args.keep = True
            return 1
        check = [str(bindir / "shaperep"), "regression", "check-paper",
                 "results/tables/paper_comparison.csv"]
        if Path(args.configfile).name == "paper.yaml":
            check.append("--subset")
        checked = subprocess.run(check, cwd=clone, capture_output=True, text=True)
        summary = {
            "commit": head, "config": args.configfile, "cores": args.cores,
            "cpu_count": os.cpu_count(), "wall_s": round(wall, 1), "cpu_s": round(cpu, 1),
            "setup_s": None if setup_s is None else round(setup_s, 1),
            "load_min": round(min(load), 2), "load_max": round(max(load), 2),
            "load_mean": round(sum(load) / len(load), 2),
            "goal_s": GOAL_S, "met": wall <= GOAL_S,
            "tables_match": checked.returncode == 0,
            "check_paper": checked.stdout.strip().splitlines(),
            "rules": rule_times(clone),
        }
    finally:
        if args.keep:
            print(f"clone kept at {clone}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)

    print(f"commit {summary['commit']}, {summary['config']}, {args.cores} cores "
          f"({summary['cpu_count']} CPUs), load {summary['load_min']}–{summary['load_max']} "
          f"(mean {summary['load_mean']})")
    if summary["setup_s"] is not None:
        print(f"setup (venv + pip install -e .): {summary['setup_s']} s")
    print(f"| wall s | CPU s | goal s | met | tables match |\n|---|---|---|---|---|\n"
          f"| {summary['wall_s']} | {summary['cpu_s']} | {GOAL_S:g} | {summary['met']} | "
          f"{summary['tables_match']} |")
    print("\n| jobs with a benchmark file | jobs | s | CPU s |\n|---|---|---|---|")
    for group, t in sorted(summary["rules"].items(), key=lambda item: -item[1]["s"]):
        print(f"| {group} | {t['jobs']} | {t['s']:.1f} | {t['cpu_s']:.1f} |")
    print("\n".join(summary["check_paper"]))
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(summary, indent=2) + "\n")
    return 0 if summary["tables_match"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
