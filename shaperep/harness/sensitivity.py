"""The sensitivity sweep (workflow target ``sensitivity``): one reconstruction choice at a time
away from the paper's setting, for every paper number.

:func:`sensitivity_plan` expands the config's ``sensitivity`` section into one entry per
(quantity, choice, setting); each names the basis (mesh, method key, α) — an ordinary
``basis`` job, so the paper's bases are reused — and the scoring (projection,
normalisation). :func:`variant_score_job` scores one sweep basis under every projection ×
normalisation × measure.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pandas as pd

from shaperep.errors import ShapeRepError
from shaperep.geometry.mesh import Mesh, normalise
from shaperep.harness.joblog import log
from shaperep.harness.request import RunRequest
from shaperep.harness.rows import SCORE_COLUMNS, row_columns, score_rows
from shaperep.io import write_csv
from shaperep.spectral.basis import Eigenbasis

OVERRIDES = ("mesh", "method", "projection", "normalisation")


def sensitivity_plan(sensitivity: Mapping[str, Any],
                     paper: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One entry per (quantity, choice, setting) of the config's ``sensitivity`` section.

    A quantity is ``{mesh, method, alpha?, name?}`` (a method key, α fixed: the paper's); a
    choice is ``{meshes?, methods?, settings}`` where ``meshes``/``methods`` restrict the
    quantities it applies to and ``settings`` maps a setting name to an override of the
    quantity: ``mesh`` (another mesh entry), ``method`` (another method key or sensitivity
    variant), ``projection`` (default: the request's), ``normalisation`` (``none``, ``area``,
    ``bbox``: :func:`shaperep.geometry.mesh.normalise`). The first setting of a choice is the
    paper's (normally ``{}``). Each entry carries the paper's value of the quantity (``paper``:
    the config ``paper`` entry of (mesh, method), if any).
    """
    printed = {(p["mesh"], p["method"]): float(p["mse"]) for p in paper}
    plan = []
    for q in sensitivity.get("quantities", []):
        alpha = q.get("alpha")
        name = q.get("name") or (q["method"] if alpha is None else f"{q['method']}@{alpha:g}")
        for choice, spec in sensitivity.get("choices", {}).items():
            if spec.get("meshes") and q["mesh"] not in spec["meshes"]:
                continue
            if spec.get("methods") and q["method"] not in spec["methods"]:
                continue
            for i, (setting, override) in enumerate(spec["settings"].items()):
                override = override or {}
                unknown = set(override) - set(OVERRIDES)
                if unknown:
                    raise ShapeRepError(f"sensitivity.choices.{choice}.settings.{setting}: "
                                        f"unknown override {sorted(unknown)}")
                plan.append({
                    "shape": q["mesh"], "quantity": name, "choice": choice,
                    "setting": str(setting), "paper_setting": i == 0,
                    "mesh": override.get("mesh", q["mesh"]),
                    "method": override.get("method", q["method"]),
                    "label": q["method"], "alpha": alpha,
                    "projection": override.get("projection"),
                    "normalisation": override.get("normalisation", "none"),
                    "paper": printed.get((q["mesh"], q["method"])),
                })
    return plan


def variant_score_job(request: Mapping[str, Any], mesh_path: str | Path,
                      basis_path: str | Path, projections: Sequence[str],
                      normalisations: Sequence[str], out: str | Path) -> pd.DataFrame:
    """Scores of one sweep basis at its own k for every projection × normalisation × the
    request's measure (the score-row columns, ``p_*`` included, plus ``normalisation``).

    Every operator is scale-equivariant (cotangent stiffness is scale free, masses and
    |K|-type weights scale uniformly, ε is relative to the median and the quadric radius is in
    rings), so the basis of the file's mesh serves the normalised one: reconstruction is
    linear in X and translation is reproduced exactly by the constant eigenfunction.
    """
    r = RunRequest.from_dict(request)
    mesh = Mesh.load(mesh_path)
    basis = Eigenbasis.load(basis_path)
    rows = []
    for normalisation in normalisations:
        scaled = normalise(mesh, normalisation)
        for row in score_rows(scaled, basis, [basis.k], r.evaluation.projections(projections),
                              [r.evaluation.measure], **r.labels.columns()):
            rows.append({**row, "normalisation": normalisation})
    frame = pd.DataFrame(rows, columns=row_columns(rows) if rows else [*SCORE_COLUMNS,
                                                                       "normalisation"])
    write_csv(frame, out)
    log.info("%s %s: %d rows", r.labels.mesh, r.labels.method, len(frame))
    return frame
