"""Spec fields are typed strictly, bounded, and every error names the field and the file."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from swarm_decision_env.cli.app import main as cli_main
from swarm_decision_env.study import ResultsDir, ResultsError, SpecError, load_spec, run_sweep
from swarm_decision_env.study import commands as study_commands
from swarm_decision_env.study.spec import PolicyEntry, SweepSpec, spec_from_dict


def _data(**top) -> dict:
    return {"policies": [{"name": "random", "env": {"n_robots": 2}}], "env": {"max_cycles": 5},
            **top}  # fmt: skip


def _fails(data: dict, message: str, tmp_path: Path) -> None:
    out = tmp_path / "results"
    with pytest.raises(SpecError, match=message):
        run_sweep(spec_from_dict(data), out, workers=1, progress=False)
    assert not out.exists()


@pytest.mark.parametrize("name", ["../../outside", "a/b", "..", ".hidden", "", "x" * 101, "a b"])
def test_unsafe_names_are_refused_before_anything_is_written(tmp_path: Path, name: str) -> None:
    _fails(_data(name=name), "name=.* is not allowed: a name is 1 to 100", tmp_path)
    assert not (tmp_path.parent / "outside").exists()
    spec = SweepSpec(name, (PolicyEntry("random"),), {"max_cycles": 5})
    with pytest.raises(SpecError, match="name="):
        run_sweep(spec, tmp_path / "results", workers=1, progress=False)
    results = ResultsDir(tmp_path / "direct", create=True)
    with pytest.raises(ResultsError, match="sweep name="):
        results.write_spec(name, {})


def test_a_label_with_a_slash_is_refused(tmp_path: Path) -> None:
    data = {"policies": [{"name": "random", "label": "ppo/v1"}]}
    _fails(data, "label=.*ppo/v1.* is not allowed", tmp_path)


@pytest.mark.parametrize(
    ("data", "message"),
    [
        pytest.param(_data(env={"n_robots": []}), r"\[env\] n_robots = \[\] is an empty grid axis",
                     id="empty-env-axis"),
        pytest.param({"policies": [{"name": "random", "env": {"comm_range": []}}]},
                     "comm_range = .* empty grid axis", id="empty-policy-axis"),
        pytest.param(_data(env={"n_robots": [2, 2]}), "repeats a value", id="repeated-axis"),
        pytest.param(_data(env={"comm_range": [1, 1.0]}), "twice", id="int-float-same-episode"),
        pytest.param(_data(maps={"enabled": "no"}), r"\[maps\] enabled must be true or false",
                     id="maps-enabled-string"),
        pytest.param(_data(maps={"cell": "big"}), r"\[maps\] cell must be a number.*big",
                     id="maps-cell-string"),
        pytest.param(_data(maps={"stagnation_s": float("inf")}), "stagnation_s=inf must be",
                     id="maps-stagnation-inf"),
        pytest.param(_data(seeds=[0, 0]), r"seeds repeat \[0\]", id="duplicate-seeds"),
        pytest.param(_data(seeds=[]), "seeds has 0 entries", id="no-seeds"),
        pytest.param(_data(seeds=[-1]), "seed -1 is not allowed", id="negative-seed"),
        pytest.param(_data(seeds=[2**63]), "is not allowed: a seed is an int", id="huge-seed"),
        pytest.param(_data(seeds=True), "seeds must be an int", id="bool-seeds"),
        pytest.param(_data(env={"max_cycles": 10**23}), "max_cycles=.* is out of range",
                     id="huge-max_cycles"),
        pytest.param({"policies": [{"name": 3}]}, "name must be a string", id="policy-name-int"),
        pytest.param(_data(env={"n_robots": {"a": 1}}), "not a table", id="env-table"),
        pytest.param(_data(imports="mod"), "imports must be a list of strings", id="imports-str"),
    ],
)
def test_bad_fields_fail_naming_the_field(tmp_path: Path, data: dict, message: str) -> None:
    _fails(data, message, tmp_path)


def test_sizes_are_bounded_before_anything_is_enumerated(tmp_path: Path) -> None:
    start = time.monotonic()
    _fails(_data(seeds=1_000_000_000_000), r"seeds=.* out of range: allowed a count", tmp_path)
    axes = {"env": {"max_cycles": list(range(1, 1001)), "rho_a": [i / 1000 for i in range(1001)]}}
    _fails(_data(**axes), "1001000 episodes: allowed at most 1000000", tmp_path)
    assert time.monotonic() - start < 10.0


def test_errors_of_a_spec_file_name_the_file(tmp_path: Path) -> None:
    bad_bytes = tmp_path / "latin1.toml"
    bad_bytes.write_bytes('name = "caf\xe9"\n'.encode("latin-1"))
    with pytest.raises(SpecError, match=r"latin1\.toml is not UTF-8"):
        load_spec(bad_bytes)
    typed = tmp_path / "typed.toml"
    typed.write_text('[[policies]]\nname = "random"\n[maps]\nenabled = "no"\n')
    with pytest.raises(SpecError, match=r"typed\.toml: \[maps\] enabled"):
        load_spec(typed)
    ranged = tmp_path / "ranged.toml"
    ranged.write_text('[[policies]]\nname = "random"\n[env]\nrho_a = 2.0\n')
    spec = load_spec(ranged)
    with pytest.raises(SpecError, match=r"ranged\.toml: .*rho_a=2\.0"):
        spec.validate()


def test_the_cli_exits_2_on_an_unsafe_name(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    path = tmp_path / "escape.toml"
    path.write_text('name = "../../outside"\n[[policies]]\nname = "random"\n')
    status = study_commands.main(["sweep", "--spec", str(path), "--out", str(tmp_path / "r")])
    assert status == 2
    assert "escape.toml: name='../../outside' is not allowed" in capsys.readouterr().err
    assert not (tmp_path / "r").exists()


def test_a_list_inside_an_axis_is_one_value_of_a_list_keyword() -> None:
    spec = spec_from_dict(_data(env={"quirks": [["light_index"], []], "max_cycles": 5}))
    assert sorted(t.env["quirks"] for t in spec.validate()) == [[], ["light_index"]]


@pytest.mark.parametrize(
    ("spec", "sets", "message"),
    [
        ('seeds = 100000\n[env]\nn_robots = [2, 3, 4, 5, 6, 7, 8, 9, 10, 11]\n'
         'comm_range = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]\n',
         [], "10000000 episodes"),
        ('[env]\nn_robots = "4"\n', [], "n_robots must be an int"),
        ("", ["n_robots=abc"], "n_robots must be an int"),
        ("", ["foo=1"], "unknown env keyword"),
    ],
    ids=["too-many-episodes", "string-int", "set-string-int", "set-unknown-keyword"],
)
def test_sweep_refuses_a_bad_spec_at_once_writing_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture, spec: str, sets: list[str], message: str
) -> None:
    path = tmp_path / "spec.toml"
    path.write_text(f'name = "bad"\n{spec}\n[[policies]]\nname = "honey_bee"\n')
    out = tmp_path / "out"
    argv = ["sweep", "--spec", str(path), "--out", str(out), "--workers", "1"]
    for item in sets:
        argv += ["--set", item]
    assert cli_main(argv) == 2  # before listing any episode (10 M of them hung it)
    err = capsys.readouterr().err
    assert "error:" in err and message in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize(
    ("text", "message"),
    [('[env]\nrender_mode = "human"\n', "render_mode"),
     ("[maps]\nenabled = true\ncell = 1e-6\n", "cells a side"),
     ("[maps]\nenabled = false\ncell = 0\n", "cell=0"),
     ("[maps]\nenabled = true\ncell = 0\n", "cell=0")],  # fmt: skip
    ids=["render-mode", "tiny-map-cell", "zero-cell-off", "zero-cell-on"],
)
def test_a_sweep_refuses_what_would_run_for_ever_or_exhaust_memory(
    tmp_path: Path, text: str, message: str
) -> None:
    path = tmp_path / "spec.toml"
    path.write_text(f'name = "bad"\n{text}\n[[policies]]\nname = "honey_bee"\n')
    with pytest.raises(SpecError, match=message):
        load_spec(path).validate()


def test_report_and_plot_refuse_a_folder_that_is_not_a_sweep_s(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    foreign = tmp_path / "foreign"
    (foreign / "rows").mkdir(parents=True)
    (foreign / "report.md").write_text("mine\n")
    for command in ("report", "plot"):
        assert cli_main([command, str(foreign)]) == 2
        assert "not a sweep's results folder" in capsys.readouterr().err
    assert (foreign / "report.md").read_text() == "mine\n"
    assert not (foreign / "figures").exists()
    with pytest.raises(ResultsError, match="no name"):
        ResultsDir("", create=True)
