"""The results of a sweep: the journal of finished runs, and the CSV and Parquet tables.

The journal (``runs.jsonl``) is the truth: one JSON line per finished run, appended and
flushed as runs finish (a torn last line is ignored). The tables are rewritten from it,
atomically (written beside, then renamed), with one row per finished run in run order,
so they are consistent whenever they are read.
"""

from __future__ import annotations

import csv
import json
import os
from pathlib import Path
from typing import Any

from aeroswarm.sweep.spec import RunSpec, SweepSpec

FIRST_COLUMNS = ("run_id", "index", "seed", "status", "error", "wall_time_s")


def read_journal(path: Path) -> list[dict[str, Any]]:
    """Every complete line of the journal (the last one may be torn by a kill)."""
    if not path.exists():
        return []
    rows = []
    for line in path.read_text().splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        if isinstance(row, dict) and "run_id" in row:
            rows.append(row)
    return rows


def repair_journal(path: Path) -> None:
    """Cut a torn last line (the sweep killed while writing it), so that the next row
    starts a line of its own; that run counts as not done and runs again."""
    if not path.exists():
        return
    data = path.read_bytes()
    end = data.rfind(b"\n") + 1
    if end < len(data):
        with path.open("r+b") as file:
            file.truncate(end)


def _columns(spec: SweepSpec, rows: list[dict[str, Any]]) -> list[str]:
    names = [*FIRST_COLUMNS[:2], *spec.parameters, *FIRST_COLUMNS[2:]]
    for row in rows:
        names.extend(key for key in row if key not in names)
    return names


def _replace(path: Path, write) -> None:
    temporary = path.with_name(f".{path.name}.tmp")
    write(temporary)
    os.replace(temporary, path)


def write_tables(folder: Path, spec: SweepSpec, runs: list[RunSpec]) -> list[dict[str, Any]]:
    """Rewrite results.csv and results.parquet from the journal; returns the rows."""
    by_id = {row["run_id"]: row for row in read_journal(folder / "runs.jsonl")}
    rows = [by_id[run.run_id] for run in runs if run.run_id in by_id]
    columns = _columns(spec, rows)

    def write_csv(path: Path) -> None:
        with path.open("w", newline="") as file:
            writer = csv.DictWriter(file, fieldnames=columns, restval="")
            writer.writeheader()
            writer.writerows(rows)

    def write_parquet(path: Path) -> None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist([{name: row.get(name) for name in columns} for row in rows])
        pq.write_table(table, path)

    _replace(folder / "results.csv", write_csv)
    if rows:
        _replace(folder / "results.parquet", write_parquet)
    return rows
