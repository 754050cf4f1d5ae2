"""The sensitivity sweep's figure: ratio to the paper of every setting, per choice and shape."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from shaperep.harness.figures.common import (
    STYLE,
    plt,
    save,
)


def sensitivity_figure(table: pd.DataFrame, png: str | Path, pdf: str | Path,
                       caption_out: str | Path) -> str:
    """One panel per choice: ratio value / paper of every quantity (x, colour: shape) under
    every setting (marker; the paper's setting filled, others open); 1 = the paper's number.
    Quantities without a paper number are drawn relative to the paper's setting."""
    plt.rcParams.update(STYLE)
    table = table.copy()
    # quantities without a paper number (e.g. the demo): relative to the paper's setting
    base = table[table["paper_setting"].astype(bool)].set_index(
        ["shape", "quantity", "choice"])["value"]
    keys = list(zip(table["shape"], table["quantity"], table["choice"], strict=True))
    relative = table["value"] / [base.get(key, float("nan")) for key in keys]
    table["ratio"] = table["ratio"].where(table["ratio"].notna(), relative)
    table = table[table["ratio"].notna()]
    choices = list(dict.fromkeys(table["choice"]))
    shapes = list(dict.fromkeys(table["shape"]))
    colours = dict(zip(shapes, plt.get_cmap("tab10").colors, strict=False))
    n_cols = min(4, len(choices))
    n_rows = -(-len(choices) // n_cols)
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.6 * n_cols, 3.4 * n_rows),
                             squeeze=False)
    parts = []
    markers = ["o", "s", "^", "D", "v", "P"]
    for ax, choice in zip(axes.flat, choices, strict=False):
        rows = table[table["choice"] == choice]
        settings = list(dict.fromkeys(rows["setting"]))
        quantities = list(dict.fromkeys(zip(rows["shape"], rows["quantity"], strict=True)))
        for x, (shape, quantity) in enumerate(quantities):
            q = rows[(rows["shape"] == shape) & (rows["quantity"] == quantity)]
            ax.plot([x, x], [q["ratio"].min(), q["ratio"].max()], "-", lw=1.5,
                    color=colours[shape], alpha=0.4)
            for _, r in q.iterrows():
                i = settings.index(r["setting"])
                ax.plot([x], [r["ratio"]], markers[i % len(markers)], ms=5,
                        color=colours[shape], mfc=colours[shape] if i == 0 else "white")
        labels = [f"{shape} {quantity}" for shape, quantity in quantities]
        ax.set_xticks(range(len(quantities)), labels, rotation=60, ha="right", fontsize=6)
        ax.set_xlim(-0.6, len(quantities) - 0.4)
        ax.axhline(1.0, color="k", lw=0.8, ls=":")
        ax.set_title(choice)
        ax.set_ylabel("ours / paper" if rows["paper"].notna().all()
                      else "ours / paper (or / paper's setting)")
        ax.grid(alpha=0.3, axis="y")
        if rows["ratio"].max() / max(rows["ratio"].min(), 1e-300) > 20:
            ax.set_yscale("log")
        ax.legend(handles=[plt.Line2D([], [], marker=markers[i % len(markers)], ls="",
                                      color="k", mfc="k" if i == 0 else "white",
                                      label=f"{setting}{' (paper)' if i == 0 else ''}")
                           for i, setting in enumerate(settings)], fontsize=6)
        spread = rows.groupby(["shape", "quantity"], sort=False)["ratio"]
        worst = (spread.max() / spread.min()).max()
        parts.append(f"{choice} ({' / '.join(settings)}): a quantity moves by up to "
                     f"×{worst:.3g}")
    for ax in list(axes.flat)[len(choices):]:
        ax.set_axis_off()
    handles = [plt.Line2D([], [], marker="o", ls="", color=c, label=s)
               for s, c in colours.items()]
    fig.legend(handles=handles, loc="upper right", fontsize=7, ncol=len(handles))
    fig.suptitle("Sensitivity: one choice at a time from the paper's setting", x=0.3)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    caption = ("Ratio of our number to the paper's for every sweep setting (one choice changed "
               "at a time from the paper's setting; filled markers: the paper's setting). "
               + "; ".join(parts) + ".")
    save(fig, png, pdf, caption, caption_out)
    return caption
