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

Row files carry Parquet page checksums (CRC-32 of every data page), checked
whenever a file is read. Opening a folder reads every row file whole: a
damaged page, a foreign file (not one row of this schema, keyed by its file
name) or a truncated file is a :class:`ResultsError` naming it, so nothing
is counted as done that cannot be read back.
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

from swarm_decision_env.config.env_config import EnvConfig
from swarm_decision_env.tasks.metrics import EpisodeMetrics
from swarm_decision_env.tasks.scenario_metrics import ScenarioRow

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
    ``seed``, every env keyword, every episode metric, the scenario columns
    (:class:`~swarm_decision_env.tasks.scenario_metrics.ScenarioRow`, null without
    a scenario; a row file from before them reads with them null), ``wall_time_s``,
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
    for f in dataclasses.fields(ScenarioRow):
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
        if not str(root).strip():
            raise ResultsError("the results folder has no name (--out ''): name a folder")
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
        if not create and not self._row_files() and not any((self.root / SPECS).glob("*.json")):
            # An empty rows/ and no spec: not a sweep's folder (plot and report would
            # write their figures and report.md into someone else's folder).
            raise ResultsError(
                f"{self.root} is not a sweep's results folder: no rows and no "
                f"{SPECS}/*.json that a sweep writes"
            )
        self._check_files()

    def _row_files(self) -> list[Path]:
        return sorted(p for p in (self.root / ROWS).iterdir() if p.suffix == ".parquet")

    def _check_files(self) -> None:
        self._verified: dict[Path, tuple[int, int, pa.Table]] = {}
        expected = schema()
        for p in self._row_files():
            self._table(p, expected)

    def _table(self, path: Path, expected: pa.Schema) -> pa.Table:
        # A file read whole and verified once is not read again while unchanged.
        info = path.stat()
        known = self._verified.get(path)
        if known is not None and known[:2] == (info.st_mtime_ns, info.st_size):
            return known[2]
        table = _read_row_file(path, expected)
        self._verified[path] = (info.st_mtime_ns, info.st_size, table)
        return table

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
        """Whether the maps of the episode ``key`` are there and readable.

        A damaged maps file (truncated, or not the maps of an episode) counts
        as missing, so that a ``--maps`` resume runs its episode again.
        """
        from swarm_decision_env.study.maps import readable_maps  # the env, only for maps

        path = self.map_path(key)
        return path.is_file() and readable_maps(path)

    def write_row(self, row: Mapping[str, Any]) -> Path:
        """Write one episode's row atomically; return its path."""
        sch = schema()
        table = pa.Table.from_pylist(
            [{f.name: _cell(row.get(f.name), f.type) for f in sch}], schema=sch
        )
        final = self.root / ROWS / f"{row['config_hash']}.parquet"
        tmp = final.with_name(f".{final.stem}.{os.getpid()}.tmp")
        pq.write_table(table, tmp, write_page_checksum=True)
        tmp.replace(final)
        return final

    def write_spec(self, name: str, spec: Mapping[str, Any]) -> Path:
        """Record a sweep spec run into this folder (one file per distinct spec)."""
        import hashlib

        from swarm_decision_env.study.fields import check_name

        check_name("sweep name", name, ResultsError)  # a file name part: no '/', no '..'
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
        expected = schema()
        tables = [self._table(p, expected) for p in files]
        if columns is not None:
            tables = [t.select([c for c in columns if c in t.column_names]) for t in tables]
        table = pa.concat_tables(tables, promote_options="default")
        return table.to_pandas()


_KEY_COLUMNS = ("config_hash", "policy", "label", "seed", "error")


def _read_row_file(path: Path, expected: pa.Schema) -> pa.Table:
    """Read one row file whole, checking its page checksums and its schema.

    Raises:
        ResultsError: Naming the file if it is damaged or not a row of this schema.
    """
    advice = "move it away and re-run, nothing was changed"
    try:
        with pq.ParquetFile(path, page_checksum_verification=True) as f:
            table = f.read()
    except (OSError, pa.ArrowException) as exc:
        raise ResultsError(f"results file {path} cannot be read ({exc}); {advice}") from exc
    names = set(table.column_names)
    missing = [c for c in _KEY_COLUMNS if c not in names]
    wrong = [
        f"{f.name} ({table.schema.field(f.name).type}, expected {f.type})"
        for f in expected
        if f.name in names
        and table.schema.field(f.name).type != f.type
        and not pa.types.is_null(table.schema.field(f.name).type)
    ]
    key = table.column("config_hash").to_pylist() if "config_hash" in names else []
    if missing or wrong or table.num_rows != 1 or key != [path.stem]:
        why = (
            f"missing columns {missing}" if missing
            else f"wrong column types {wrong[:3]}" if wrong
            else f"{table.num_rows} rows, a row file holds 1" if table.num_rows != 1
            else f"its config_hash {key[0]!r} is not its file name"
        )  # fmt: skip
        raise ResultsError(f"results file {path} is not a row of this package ({why}); {advice}")
    return table
