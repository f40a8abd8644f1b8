"""The ground-truth benchmark's results as markdown: the page under ``docs/validation/`` and the
README's accuracy table, written from the numbers the run measured (never typed)."""

from __future__ import annotations

import datetime
import os
import re
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from wrinkles.synthetic.suite import FAMILIES, PROFILE_FAMILIES, SWEEP_SLOPES_DEG

DEFAULT, LITERAL, FLAT = "robust (default)", "literal section 3.1", "flat normal (no detail)"
README_BEGIN, README_END = "<!-- accuracy: written by benchmarks/ground_truth.py -->", "<!-- /accuracy -->"


@dataclass
class Results:
    """One run of ``benchmarks/ground_truth.py``: ``table[row][(family, realistic)]`` the crease
    error (degrees), ``false_detail[row][(family, realistic)]`` the flat-skin false detail,
    ``sweep[row]`` the depth sweep's cells (slope by slope, clean then realistic)."""

    which: str
    seeds: list[int]
    cols: list[tuple[str, bool]]
    flat_cols: list[tuple[str, bool]]
    table: dict[str, dict]
    false_detail: dict[str, dict]
    sweep: dict[str, list[float]]

    def mean5(self, row: str, realistic: bool) -> float:
        """The mean over the five profile families."""
        return float(np.mean([self.table[row][(f, realistic)] for f in PROFILE_FAMILIES]))

    def worst(self, row: str) -> tuple[float, str]:
        """The worst column of a row and its name."""
        key = max(self.cols, key=lambda c: self.table[row][c])
        return self.table[row][key], label(key)


def label(col: tuple[str, bool]) -> str:
    return f"{col[0]} {'realistic' if col[1] else 'clean'}"


def _atomic_write(path: str | os.PathLike, text: str) -> None:
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def _cells(values) -> str:
    return " | ".join(f"{v:.2f}" for v in values)


def _targets(r: Results) -> list[str]:
    """Issue 10's figures, met or not, from the run."""
    d, lit = r.table[DEFAULT], r.table[LITERAL]
    closest = min(r.cols, key=lambda c: lit[c] - d[c])
    worst_flat = max(r.flat_cols, key=lambda c: r.false_detail[DEFAULT][c])
    cells = r.sweep.get(DEFAULT, [])
    rows = [
        ("mean of the five profiles, clean", "at most 8", r.mean5(DEFAULT, False) <= 8, f"{r.mean5(DEFAULT, False):.2f}"),
        ("mean of the five profiles, realistic", "at most 10.5", r.mean5(DEFAULT, True) <= 10.5,
         f"{r.mean5(DEFAULT, True):.2f}"),
        ("worst family", "at most 14", r.worst(DEFAULT)[0] <= 14, "{:.2f} ({})".format(*r.worst(DEFAULT))),
        ("below literal on every family", "every family", all(d[c] < lit[c] for c in r.cols),
         f"closest: {label(closest)}, {d[closest]:.2f} against {lit[closest]:.2f}"),
        ("flat-skin false detail, every family", "at most 0.8", r.false_detail[DEFAULT][worst_flat] <= 0.8,
         f"{r.false_detail[DEFAULT][worst_flat]:.2f} ({label(worst_flat)})"),
        ("depth sweep, walls 5 to 30 degrees", "within 0.75 to 1.25", bool(cells) and all(0.75 <= c <= 1.25 for c in cells),
         f"{min(cells):.2f} to {max(cells):.2f}" if cells else "not run"),
    ]  # fmt: skip
    return [f"| {a} | {b} | {v} | {'met' if ok else '**not met**'} |" for a, b, ok, v in rows]


def write_page(path: str | os.PathLike, r: Results, command: str) -> None:
    """``path``: every table of the run, and issue 10's figures against it."""
    head = [f"{f} C | {f} R" for f in FAMILIES]
    lines = [
        f"# Ground truth, {r.which} seeds {r.seeds}",
        "",
        f"*Written by `{command}` on {datetime.date.today().isoformat()}; do not edit, run it again.*",
        "",
        "Mean angular error (degrees) on crease pixels (true tilt above 3 degrees); C clean, R realistic.",
        "",
        "| method | " + " | ".join(head) + " | mean of five C | mean of five R |",
        "|---" * (2 * len(FAMILIES) + 3) + "|",
    ]
    for row, errs in r.table.items():
        name = f"**{row}**" if row == DEFAULT else row
        lines.append(
            f"| {name} | {_cells(errs[c] for c in r.cols)} | {r.mean5(row, False):.2f} | {r.mean5(row, True):.2f} |"
        )
    lines += ["", "## Flat-skin false detail", "", "Mean measured tilt (degrees) where the truth is flat.", ""]
    lines += ["| method | " + " | ".join(label(c) for c in r.flat_cols) + " |", "|---" * (len(r.flat_cols) + 1) + "|"]
    for row, fd in r.false_detail.items():
        if row in r.sweep:
            lines.append(f"| {row} | {_cells(fd[c] for c in r.flat_cols)} |")
    lines += ["", "## Depth sweep", "", "Mean measured tilt over the true one on crease pixels (1.00: proportional),"]
    lines += ["the first two seeds.", ""]
    slopes = [f"{s:g} deg {k}" for s in SWEEP_SLOPES_DEG for k in ("C", "R")]
    lines += ["| method | " + " | ".join(slopes) + " |", "|---" * (len(slopes) + 1) + "|"]
    lines += [f"| {row} | {_cells(cells)} |" for row, cells in r.sweep.items()]
    lines += [
        "",
        "## Issue 10's figures",
        "",
        "| figure | target | measured | |",
        "|---|---|---|---|",
        *_targets(r),
        "",
    ]
    _atomic_write(path, "\n".join(lines))


def write_readme_table(path: str | os.PathLike, r: Results) -> None:
    """The README's three-row accuracy table (robust, literal, flat), between its markers."""
    text = Path(path).read_text()
    if README_BEGIN not in text or README_END not in text:
        raise SystemExit(f"{path}: no accuracy markers ({README_BEGIN} ... {README_END})")
    rows = [
        "| method | mean of five profiles, clean | realistic | worst family |",
        "|---|---|---|---|",
    ]
    for row in (DEFAULT, LITERAL, FLAT):
        rows.append(
            f"| {row} | {r.mean5(row, False):.2f} | {r.mean5(row, True):.2f} | "
            + "{:.2f} ({})".format(*r.worst(row))
            + " |"
        )
    block = "\n".join(
        [
            README_BEGIN,
            "",
            f"*{r.which.capitalize()} seeds {r.seeds}, degrees of angular error on crease pixels.*",
            "",
            *rows,
            "",
            README_END,
        ]
    )
    new = re.sub(re.escape(README_BEGIN) + ".*?" + re.escape(README_END), lambda m: block, text, flags=re.S)
    _atomic_write(path, new)
