"""Where trial results go as they come: a JSON report, a CSV table, a plot of rates with intervals."""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path

from knotasp.runners.trials import summary

CSV_COLUMNS = (
    "mode", "knot", "seed", "held_out", "success", "final", "true_final", "steps", "retries", "replans",
    "wall_seconds", "sim_seconds", "young", "friction", "table_friction", "length", "message",
)  # fmt: skip


def groups(reports: list[dict]) -> dict[tuple[str, str], list[dict]]:
    """Reports by (mode, knot), in the order first seen."""
    by: dict[tuple[str, str], list[dict]] = {}
    for r in reports:
        by.setdefault((r["mode"], r["knot"]), []).append(r)
    return by


def summaries(reports: list[dict]) -> list[dict]:
    return [{"mode": mode, "knot": knot} | summary(rs) for (mode, knot), rs in groups(reports).items()]


class TrialLog:
    """Writes every trial the moment it finishes, so that a crash or an interruption loses none."""

    def __init__(self, json_path: str | None, csv_path: str | None) -> None:
        self.json_path, self.csv_path = json_path, csv_path
        self.reports: list[dict] = []
        if csv_path:
            with open(csv_path, "w", newline="") as f:
                csv.writer(f).writerow(CSV_COLUMNS)
        self.write_json()  # an empty report from the start: a run stopped early still leaves one

    def add(self, report: dict) -> None:
        self.reports.append(report)
        if self.csv_path:
            row = report | {"steps": len(report["steps"])}
            with open(self.csv_path, "a", newline="") as f:
                csv.writer(f).writerow([row.get(column, "") for column in CSV_COLUMNS])
        self.write_json()

    def write_json(self) -> None:
        if not self.json_path:
            return
        ordered = sorted(self.reports, key=lambda r: (r["mode"], r["knot"], r["seed"]))
        data = {"summary": summaries(ordered), "trials": ordered}
        partial = Path(self.json_path).with_suffix(".partial")
        partial.write_text(json.dumps(data, indent=1))
        os.replace(partial, self.json_path)  # never a half-written report


def plot(reports: list[dict], path: str) -> None:
    """Success rate per knot and task with its 95% Wilson interval (matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = summaries(reports)
    labels = [f"{r['mode']} {r['knot']}" for r in rows]
    rates = [r["rate"] for r in rows]
    below = [r["rate"] - r["wilson_95"][0] for r in rows]
    above = [r["wilson_95"][1] - r["rate"] for r in rows]
    fig, ax = plt.subplots(figsize=(max(4.0, 1.1 * len(rows) + 1.5), 3.6))
    ax.bar(range(len(rows)), rates, color="#c8501e", alpha=0.8)
    ax.errorbar(range(len(rows)), rates, yerr=[below, above], fmt="none", ecolor="black", capsize=5)
    for x, r in enumerate(rows):
        ax.text(x, 0.03, f"{r['successes']}/{r['trials']}", ha="center", color="white", weight="bold")
    ax.set_xticks(range(len(rows)), labels, rotation=20, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate (95% Wilson interval)")
    seeds = sorted({r["seed"] for r in reports})
    ax.set_title(f"seeds {seeds[0]}-{seeds[-1]}" + (" (held out)" if all(r["held_out"] for r in reports) else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
