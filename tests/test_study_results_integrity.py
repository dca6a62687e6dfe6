"""Results prove themselves: page checksums, whole reads, foreign files named, exit status 2."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pyarrow.parquet as pq
import pytest

from swarm_decision_env.study import ResultsDir, ResultsError, commands, run_sweep
from swarm_decision_env.study.runner import pending_tasks
from swarm_decision_env.study.spec import PolicyEntry, SweepSpec

SPEC = SweepSpec("s", (PolicyEntry("random", env={"n_robots": [2, 3]}),), {"max_cycles": 5}, (0,))


@pytest.fixture
def results(tmp_path: Path) -> Path:
    root = tmp_path / "results"
    assert run_sweep(SPEC, root, workers=1, progress=False).ran == 2
    return root


def _damage_a_page(path: Path, column: str = "wall_time_s") -> None:
    """Flip the last byte of ``column``'s first page: the footer stays intact."""
    meta = pq.ParquetFile(path).metadata
    names = [meta.schema.column(i).name for i in range(meta.num_columns)]
    chunk = meta.row_group(0).column(names.index(column))
    data = bytearray(path.read_bytes())
    data[chunk.data_page_offset - 1] ^= 0xFF  # inside the page before the data page
    path.write_bytes(bytes(data))


def test_rows_are_written_with_page_checksums(results: Path) -> None:
    for path in (results / "rows").glob("*.parquet"):
        # A reader that verifies finds a checksum on every page (none missing, none wrong).
        table = pq.read_table(path, page_checksum_verification=True)
        assert table.num_rows == 1
        _damage_a_page(path)
        with pytest.raises(OSError, match="CRC"):
            pq.read_table(path, page_checksum_verification=True)


def test_a_damaged_page_under_an_intact_footer_is_named_and_not_counted(results: Path) -> None:
    victim = sorted((results / "rows").glob("*.parquet"))[0]
    _damage_a_page(victim)
    assert pq.read_schema(victim) is not None  # the footer alone looks fine
    with pytest.raises(ResultsError, match=f"{victim.name} cannot be read.*CRC"):
        ResultsDir(results)
    with pytest.raises(ResultsError, match=victim.name):
        run_sweep(SPEC, results, workers=1, progress=False)  # resume: nothing re-counted


@pytest.mark.parametrize(
    "argv",
    [
        ["plot", "{root}"],
        ["report", "{root}"],
        ["sweep", "--preset", "smoke", "--out", "{root}", "--maps", "--no-progress"],
        ["sweep", "--preset", "smoke", "--out", "{root}", "--retry-errors", "--no-progress"],
    ],
    ids=["plot", "report", "maps", "retry-errors"],
)
def test_every_command_exits_2_naming_a_damaged_file(
    results: Path, argv: list[str], capsys: pytest.CaptureFixture
) -> None:
    victim = sorted((results / "rows").glob("*.parquet"))[0]
    _damage_a_page(victim)
    before = {p: p.read_bytes() for p in results.rglob("*") if p.is_file()}
    assert commands.main([a.format(root=results) for a in argv]) == 2
    assert victim.name in capsys.readouterr().err
    assert {p: p.read_bytes() for p in results.rglob("*") if p.is_file()} == before


@pytest.mark.parametrize(
    ("frame", "why"),
    [
        pytest.param(pd.DataFrame({"a": [1, 2]}), "missing columns", id="foreign-columns"),
        pytest.param(pd.DataFrame({"config_hash": ["x"], "policy": [1], "label": ["l"],
                                   "seed": [0], "error": [None]}),
                     "wrong column types", id="wrong-types"),  # fmt: skip
    ],
)
def test_a_foreign_parquet_file_is_named_with_exit_2(
    results: Path, frame: pd.DataFrame, why: str, capsys: pytest.CaptureFixture
) -> None:
    foreign = results / "rows" / "foreign.parquet"
    frame.to_parquet(foreign)
    with pytest.raises(ResultsError, match=f"foreign.parquet is not a row of this package.*{why}"):
        ResultsDir(results)
    assert commands.main(["report", str(results)]) == 2
    assert "foreign.parquet" in capsys.readouterr().err


def test_a_row_under_another_name_is_not_counted_as_done(results: Path) -> None:
    rows = sorted((results / "rows").glob("*.parquet"))
    copy = rows[0].with_name("0123456789abcdef0123.parquet")
    copy.write_bytes(rows[0].read_bytes())
    with pytest.raises(ResultsError, match="config_hash .* is not its file name"):
        pending_tasks(SPEC, ResultsDir(results))
