"""The results dataset: one Parquet file per finished episode.

Layout of a results folder::

    results/
      rows/<config_hash>.parquet   one row per episode, written when it finishes
      maps/<config_hash>.npz       its congestion maps (sweeps run with --maps)
      specs/<name>-<hash>.json     every sweep spec run into this folder
      figures/                     written by `swarm-decision plot`
      report.md                    written by `swarm-decision report`

Each file is written to a temporary name and renamed into place, so a killed
sweep leaves only whole rows; the config hash is the row key, so a re-run
skips the rows already there. A row is only ever replaced by a re-run of
its own episode (``--retry-errors`` for a row that recorded an error, or
``--maps`` for a row without its maps file); nothing is removed, and an
unreadable file stops the sweep before any episode runs.
"""

from __future__ import annotations

import dataclasses
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from swarm_decision_env.config import EnvConfig
from swarm_decision_env.metrics import EpisodeMetrics

ROWS = "rows"
MAPS = "maps"
SPECS = "specs"


class ResultsError(OSError):
    """A results folder that cannot be used; the message names the problem."""


def _arrow_type(annotation: str, default: Any = None) -> pa.DataType:
    base = annotation.replace(" ", "").replace("|None", "")
    if base == "bool":
        return pa.bool_()
    if base == "int":
        return pa.int64()
    if base == "float":
        return pa.float64()
    return pa.string()


def env_columns() -> list[str]:
    """Return the env keyword columns (every keyword of :class:`EnvConfig`)."""
    return [f.name for f in dataclasses.fields(EnvConfig)]


def metric_columns() -> list[str]:
    """Return the episode metric columns (every field of :class:`EpisodeMetrics`)."""
    return [f.name for f in dataclasses.fields(EpisodeMetrics)]


def schema() -> pa.Schema:
    """Return the schema of a row.

    Columns: ``config_hash``, ``policy``, ``label``, ``policy_params`` (JSON),
    ``seed``, every env keyword, every episode metric, ``wall_time_s``,
    ``version`` and ``error`` (null unless the episode raised).
    """
    fields = [
        pa.field("config_hash", pa.string(), nullable=False),
        pa.field("policy", pa.string()),
        pa.field("label", pa.string()),
        pa.field("policy_params", pa.string()),
        pa.field("seed", pa.int64()),
    ]
    for f in dataclasses.fields(EnvConfig):
        fields.append(pa.field(f.name, _arrow_type(str(f.type))))
    for f in dataclasses.fields(EpisodeMetrics):
        fields.append(pa.field(f.name, _arrow_type(str(f.type))))
    fields += [
        pa.field("wall_time_s", pa.float64()),
        pa.field("version", pa.string()),
        pa.field("error", pa.string()),
    ]
    return pa.schema(fields)


def _cell(value: Any, typ: pa.DataType) -> Any:
    if value is None:
        return None
    if pa.types.is_string(typ) and not isinstance(value, str):
        return json.dumps(value) if isinstance(value, Mapping | list) else repr(value)
    return value


class ResultsDir:
    """A results folder, checked on opening.

    Args:
        root: The folder (created with ``create=True`` if missing).
        create: Create the folder and its subfolders if needed (a sweep);
            otherwise it must already hold rows (plot, report).

    Raises:
        ResultsError: If the path is not a usable folder, cannot be written
            (when ``create``), or holds a row file that cannot be read.
    """

    def __init__(self, root: str | Path, create: bool = False) -> None:
        self.root = Path(root)
        if self.root.exists() and not self.root.is_dir():
            raise ResultsError(f"results path {self.root} exists and is not a folder")
        if create:
            try:
                for sub in (ROWS, MAPS, SPECS):
                    (self.root / sub).mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise ResultsError(f"cannot create results folder {self.root}: {exc}") from exc
            if not os.access(self.root / ROWS, os.W_OK | os.X_OK):
                raise ResultsError(f"results folder {self.root / ROWS} is not writable")
        elif not (self.root / ROWS).is_dir():
            raise ResultsError(f"{self.root} is not a results folder (no {ROWS}/ inside)")
        if not os.access(self.root / ROWS, os.R_OK | os.X_OK):
            raise ResultsError(f"results folder {self.root / ROWS} is not readable")
        self._check_files()

    def _row_files(self) -> list[Path]:
        return sorted(p for p in (self.root / ROWS).iterdir() if p.suffix == ".parquet")

    def _check_files(self) -> None:
        for p in self._row_files():
            try:
                pq.read_schema(p)
            except (OSError, pa.ArrowException) as exc:
                raise ResultsError(
                    f"results file {p} cannot be read ({exc}); move it away and re-run, "
                    "nothing was changed"
                ) from exc

    def keys(self) -> set[str]:
        """Return the config hashes of the rows already written."""
        return {p.stem for p in self._row_files()}

    def error_keys(self) -> set[str]:
        """Return the config hashes of rows that recorded an error."""
        df = self.read(columns=["config_hash", "error"])
        return set(df.loc[df["error"].notna(), "config_hash"])

    def map_path(self, key: str) -> Path:
        """Return where the maps of the episode ``key`` live."""
        return self.root / MAPS / f"{key}.npz"

    def has_maps(self, key: str) -> bool:
        """Whether the maps of the episode ``key`` are there."""
        return self.map_path(key).is_file()

    def write_row(self, row: Mapping[str, Any]) -> Path:
        """Write one episode's row atomically; return its path."""
        sch = schema()
        table = pa.Table.from_pylist(
            [{f.name: _cell(row.get(f.name), f.type) for f in sch}], schema=sch
        )
        final = self.root / ROWS / f"{row['config_hash']}.parquet"
        tmp = final.with_name(f".{final.stem}.{os.getpid()}.tmp")
        pq.write_table(table, tmp)
        tmp.replace(final)
        return final

    def write_spec(self, name: str, spec: Mapping[str, Any]) -> Path:
        """Record a sweep spec run into this folder (one file per distinct spec)."""
        import hashlib

        blob = json.dumps(spec, sort_keys=True, indent=2)
        digest = hashlib.sha256(blob.encode()).hexdigest()[:12]
        path = self.root / SPECS / f"{name}-{digest}.json"
        if not path.exists():
            tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
            tmp.write_text(blob)
            tmp.replace(path)
        return path

    def read(self, columns: list[str] | None = None) -> pd.DataFrame:
        """Return every row as a DataFrame (empty, with the schema's columns, if none)."""
        files = self._row_files()
        if not files:
            return schema().empty_table().to_pandas()
        tables = [pq.read_table(p, columns=columns) for p in files]
        table = pa.concat_tables(tables, promote_options="default")
        return table.to_pandas()
