"""The benchmark's leaderboard: per category and overall, per measure and k level, from the
tidy rows of the per-(mesh, method) jobs (:mod:`shaperep.harness.benchmark.job`).

For one (category, measure, level):

- each method is scored in its **best projection**: the projection with the smallest
  geometric-mean error over the meshes where it scored in every projection (chosen once per
  method and measure, over all meshes, at every level alike);
- **ratio to the reference** (``lbo`` when it runs, else the first method): the method's error
  over the reference's on the same mesh; ``median_ratio`` is its median over the meshes where
  both are ``ok``;
- **rank**: 1 for the smallest error among the methods ``ok`` on a mesh (ties share the
  smallest rank); ``mean_rank`` over the meshes where the method is ``ok``; **wins**: meshes
  where it ranks 1 (ties count for each);
- **95 % bootstrap intervals** over meshes (``n_boot`` resamples of the category's meshes with
  replacement, ``numpy.random.default_rng(seed)``, percentiles 2.5 and 97.5) of the median
  ratio and the mean rank;
- ``skipped`` and ``failed`` rows are kept (counted in ``n_skipped``/``n_failed``, listed in
  the per-mesh table with their reason) and never ranked; ``n_cut`` counts meshes whose basis
  ended inside an eigenvalue cluster (``cluster_cut``, when the engine reports it).
"""

from __future__ import annotations

import contextlib
import warnings
from collections.abc import Iterator, Mapping, Sequence

import numpy as np
import pandas as pd

from shaperep.io import markdown_table

ALL = "all"
BOARD_COLUMNS = ["category", "measure", "level", "method", "projection", "n_meshes", "n_ok",
                 "n_skipped", "n_failed", "n_cut", "median_ratio", "median_ratio_lo",
                 "median_ratio_hi", "mean_rank", "mean_rank_lo", "mean_rank_hi", "wins",
                 "reference", "median_seconds", "n_params"]


def best_projections(rows: pd.DataFrame) -> dict[tuple[str, str], str]:
    """{(method, measure): projection} with the smallest geometric-mean error over the meshes
    and levels scored in every projection of that method (``ok`` rows only)."""
    ok = rows[rows["status"] == "ok"]
    best = {}
    for (method, measure), group in ok.groupby(["method", "measure"], sort=False):
        table = group.pivot_table(index=["mesh", "k"], columns="projection", values="mse",
                                  aggfunc="first").dropna()
        if table.empty:
            table = group.pivot_table(index=["mesh", "k"], columns="projection", values="mse",
                                      aggfunc="first")
        best[(method, measure)] = str(np.log(table.clip(lower=1e-300)).mean().idxmin())
    return best


def _bootstrap(values: np.ndarray, stat, rng: np.random.Generator, n_boot: int
               ) -> tuple[np.ndarray, np.ndarray]:
    """Percentile 95 % interval of ``stat`` (column-wise, NaN-aware) over row resamples of
    ``values`` (meshes × methods)."""
    n = len(values)
    draws = np.empty((n_boot, values.shape[1]))
    for b in range(n_boot):
        sample = values[rng.integers(0, n, n)]
        with np.errstate(all="ignore"), _quiet():
            draws[b] = stat(sample)
    with _quiet():
        return np.nanpercentile(draws, 2.5, axis=0), np.nanpercentile(draws, 97.5, axis=0)


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence numpy's all-NaN-slice warnings (a method ok on no mesh of a resample)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        yield


def board(rows: pd.DataFrame, methods: Sequence[str], category: str = ALL,
          n_boot: int = 1000, seed: int = 0,
          projections: Mapping[tuple[str, str], str] | None = None) -> pd.DataFrame:
    """The leaderboard (:data:`BOARD_COLUMNS`) of ``rows`` (one category's meshes) for every
    (measure, level); see the module docstring. ``projections``: the best projection per
    (method, measure) (default: :func:`best_projections` of ``rows``)."""
    methods = list(methods)
    projections = projections or best_projections(rows)
    reference = "lbo" if "lbo" in methods else methods[0]
    meshes = list(dict.fromkeys(rows["mesh"]))
    status = rows.drop_duplicates(["mesh", "method"]).set_index(["mesh", "method"])["status"]
    out = []
    ok = rows[rows["status"] == "ok"]
    measures = list(dict.fromkeys(ok["measure"])) or list(dict.fromkeys(rows["measure"]))
    levels = sorted(ok["level"].dropna().unique())
    for measure in measures:
        for level in levels:
            mine = ok[(ok["measure"] == measure) & (ok["level"] == level)]
            keep = [projections.get((m, measure)) for m in mine["method"]]
            mine = mine[mine["projection"].to_numpy() == np.array(keep, dtype=object)]
            table = (mine.pivot_table(index="mesh", columns="method", values="mse",
                                      aggfunc="first")
                     .reindex(index=meshes, columns=methods))
            errors = table.to_numpy(dtype=float)
            ratio = errors / errors[:, [methods.index(reference)]]
            ranks = table.rank(axis=1, method="min").to_numpy(dtype=float)
            rng = np.random.default_rng(seed)
            lo_r, hi_r = _bootstrap(ratio, lambda s: np.nanmedian(s, axis=0), rng, n_boot)
            lo_k, hi_k = _bootstrap(ranks, lambda s: np.nanmean(s, axis=0), rng, n_boot)
            with _quiet():
                median_ratio = np.nanmedian(ratio, axis=0)
                mean_rank = np.nanmean(ranks, axis=0)
            for j, method in enumerate(methods):
                state = [status.get((mesh, method), "missing") for mesh in meshes]
                sub = mine[mine["method"] == method]
                cut = sub.drop_duplicates("mesh")["cluster_cut"] if "cluster_cut" in sub \
                    else pd.Series(dtype=object)
                out.append({
                    "category": category, "measure": measure, "level": float(level),
                    "method": method, "projection": projections.get((method, measure)),
                    "n_meshes": len(meshes), "n_ok": int(np.isfinite(errors[:, j]).sum()),
                    "n_skipped": state.count("skipped"), "n_failed": state.count("failed"),
                    "n_cut": int(cut.map(_truthy).sum()),
                    "median_ratio": median_ratio[j], "median_ratio_lo": lo_r[j],
                    "median_ratio_hi": hi_r[j], "mean_rank": mean_rank[j],
                    "mean_rank_lo": lo_k[j], "mean_rank_hi": hi_k[j],
                    "wins": int((ranks[:, j] == 1).sum()), "reference": reference,
                    "median_seconds": float(sub["seconds"].median()) if len(sub) else np.nan,
                    "n_params": int(sub["n_params"].max()) if len(sub) else 0})
    frame = pd.DataFrame(out, columns=BOARD_COLUMNS)
    return frame.sort_values(["measure", "level", "mean_rank", "median_ratio"],
                             kind="stable", na_position="last").reset_index(drop=True)


def _truthy(value) -> bool:
    return str(value).strip().lower() in {"true", "1", "1.0", "yes"}


def boards(rows: pd.DataFrame, methods: Sequence[str], categories: Mapping[str, Sequence[str]],
           n_boot: int = 1000, seed: int = 0) -> pd.DataFrame:
    """Overall (``all``) and per-category boards in one table; ``categories``: category →
    its mesh keys (a category with no mesh in ``rows`` is left out). The best projection is
    chosen once, on all meshes, and used in every category."""
    projections = best_projections(rows)
    parts = [board(rows, methods, ALL, n_boot, seed, projections)]
    for name, members in categories.items():
        sub = rows[rows["mesh"].isin(list(members))]
        if len(sub):
            parts.append(board(sub, methods, name, n_boot, seed, projections))
    return pd.concat(parts, ignore_index=True)


def per_mesh(rows: pd.DataFrame, projections: Mapping[tuple[str, str], str]) -> pd.DataFrame:
    """One row per (mesh, method, measure, level) in the method's best projection, and one per
    skipped or failed (mesh, method) with its reason (level and error empty)."""
    ok = rows[rows["status"] == "ok"]
    keep = [projections.get((m, s)) for m, s in zip(ok["method"], ok["measure"], strict=True)]
    ok = ok[ok["projection"].to_numpy() == np.array(keep, dtype=object)]
    bad = rows[rows["status"] != "ok"].drop_duplicates(["mesh", "method"])
    columns = ["mesh", "n_vertices", "method", "status", "reason", "measure", "level", "k",
               "projection", "alpha", "mse", "seconds", "n_params", "cluster_cut",
               "k_cluster_end"]
    return pd.concat([ok, bad], ignore_index=True).reindex(columns=columns)


def markdown(frame: pd.DataFrame, labels: Mapping[str, str]) -> str:
    """Markdown sections of :func:`boards`' table: one per (category, measure, level)."""
    text = []
    for (category, measure, level), part in frame.groupby(["category", "measure", "level"],
                                                          sort=False):
        first = part.iloc[0]
        text.append(f"### {category}: {measure}, k = {level:.0%} of n "
                    f"({first['n_meshes']} meshes; error relative to {first['reference']})\n")
        header = ["method", "projection", "ok / skipped / failed", "median ratio [95 % CI]",
                  "mean rank [95 % CI]", "wins", "cut clusters", "median s"]
        body = [[labels.get(r["method"], r["method"]), r["projection"],
                 f"{r['n_ok']} / {r['n_skipped']} / {r['n_failed']}",
                 f"{_num(r['median_ratio'])} [{_num(r['median_ratio_lo'])}, "
                 f"{_num(r['median_ratio_hi'])}]",
                 f"{_num(r['mean_rank'], 2)} [{_num(r['mean_rank_lo'], 2)}, "
                 f"{_num(r['mean_rank_hi'], 2)}]", r["wins"], r["n_cut"],
                 _num(r["median_seconds"], 1)] for _, r in part.iterrows()]
        text.append(markdown_table(header, body))
        text.append("")
    return "\n".join(text)


def _num(value, digits: int = 3) -> str:
    return "–" if value is None or not np.isfinite(value) else f"{value:.{digits}f}"
