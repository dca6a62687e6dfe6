"""Sweep specs: presets, TOML files, config hashes and validation before any episode runs."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from swarm_decision_env.study import ResultsDir, ResultsError, SpecError, load_spec, preset
from swarm_decision_env.study.presets import DOL_SIZES, HB_SIZES
from swarm_decision_env.study.runner import run_sweep
from swarm_decision_env.study.spec import (
    MapSpec,
    PolicyEntry,
    SweepSpec,
    config_hash,
    spec_from_dict,
)

STRATEGIES = ["honey_bee", "stigmergy", "division_of_labor", "random"]


def test_paper_preset_is_the_study_grid() -> None:
    spec = preset("paper")
    tasks = spec.validate(STRATEGIES)
    assert len(tasks) == 2970
    assert len({t.key for t in tasks}) == 2970
    by_policy = {p.name: p.env["n_robots"] for p in spec.policies}
    assert by_policy == {
        "honey_bee": HB_SIZES,
        "stigmergy": HB_SIZES,
        "division_of_labor": DOL_SIZES,
    }
    assert spec.env["comm_range"] == [0.4, 0.8, 1.2]
    assert spec.seeds == tuple(range(30))
    assert not spec.maps.enabled


def test_set_overrides_every_policy_and_matches_the_spec_file_rows(tmp_path: Path) -> None:
    """``sweep --set physics=fast`` gives the rows of a spec file with that keyword in [env]."""
    spec = preset("paper").with_env({"physics": "fast", "n_robots": [4, 6]})
    tasks = spec.validate(STRATEGIES)
    assert len(tasks) == 3 * 2 * 3 * 30  # the per-policy N axes gave way to the override
    assert {t.env["physics"] for t in tasks} == {"fast"}
    assert {t.env["n_robots"] for t in tasks} == {4, 6}
    path = tmp_path / "paper_fast.toml"
    path.write_text(
        'name = "paper"\nseeds = 30\n[env]\ncomm_range = [0.4, 0.8, 1.2]\nmax_cycles = 60000\n'
        'physics = "fast"\nn_robots = [4, 6]\n'
        + "".join(f'[[policies]]\nname = "{n}"\n' for n in STRATEGIES[:3])
    )
    assert {t.key for t in load_spec(path).validate(STRATEGIES)} == {t.key for t in tasks}
    with pytest.raises(SpecError, match="physics"):
        preset("smoke").with_env({"physics": "ode"}).validate(STRATEGIES)
    assert preset("smoke").with_env({}) == preset("smoke")


@pytest.mark.parametrize("name", ["quick", "smoke"])
def test_small_presets_validate(name: str) -> None:
    tasks = preset(name).validate(STRATEGIES)
    assert 0 < len(tasks) < 100


def test_unknown_preset() -> None:
    with pytest.raises(SpecError, match="unknown preset 'nope'"):
        preset("nope")


def test_config_hash_resolves_defaults_and_is_stable() -> None:
    a = config_hash("random", {}, {"n_robots": 4}, 0)
    assert a == config_hash("random", {}, {"n_robots": 4, "comm_range": 0.8}, 0)
    assert a != config_hash("random", {}, {"n_robots": 4}, 1)
    assert a != config_hash("random", {"x": 1}, {"n_robots": 4}, 0)
    assert a != config_hash("stigmergy", {}, {"n_robots": 4}, 0)
    # an int written for a float keyword is the same episode (comm_range = 1 in TOML)
    assert config_hash("random", {}, {"comm_range": 1}, 0) == config_hash(
        "random", {}, {"comm_range": 1.0}, 0
    )


def test_config_hash_keeps_the_keys_of_the_world_before_the_relay() -> None:
    # The key a `paper` sweep (fast physics) wrote before `beacon_relay` existed:
    # the same episode with the relay off resumes under it, the default gets a new one.
    env = {"n_robots": 20, "comm_range": 0.4, "max_cycles": 60_000, "physics": "fast"}
    before = "c3d5aea06f2ca900faa2"
    assert config_hash("stigmergy", {}, {**env, "beacon_relay": False}, 3) == before
    assert config_hash("stigmergy", {}, env, 3) != before


def test_config_hash_follows_the_content_of_a_model_file(tmp_path: Path) -> None:
    model = tmp_path / "model.zip"
    model.write_bytes(b"first model")
    params = {"path": str(model)}
    first = config_hash("learned", params, {"n_robots": 4}, 0)
    assert first == config_hash("learned", params, {"n_robots": 4}, 0)
    model.write_bytes(b"retrained model, same path")  # a resumed sweep must not keep old rows
    assert config_hash("learned", params, {"n_robots": 4}, 0) != first
    missing = {"path": str(tmp_path / "absent.zip")}
    assert config_hash("learned", missing, {"n_robots": 4}, 0) != first


def test_toml_round_trip(tmp_path: Path) -> None:
    path = tmp_path / "my.toml"
    path.write_text(
        """
name = "mine"
seeds = [3, 5]
[env]
comm_range = [0.4, 1.2]
max_cycles = 100
[[policies]]
name = "random"
label = "rnd"
env = { n_robots = [2, 4, 6] }
[maps]
enabled = true
intervals = { late = [0.5, 1.0] }
subsets = ["all"]
"""
    )
    spec = load_spec(path)
    tasks = spec.validate(STRATEGIES)
    assert len(tasks) == 2 * 3 * 2
    assert {t.label for t in tasks} == {"rnd"}
    assert {t.seed for t in tasks} == {3, 5}
    assert spec.maps.intervals == {"late": (0.5, 1.0)}
    again = spec_from_dict(spec.to_dict())
    assert [t.key for t in again.tasks()] == [t.key for t in tasks]


BAD = [
    ({"policies": [{"name": "no_such_policy"}]}, "unknown policy 'no_such_policy'"),
    (
        {"policies": [{"name": "random"}], "env": {"n_robot": 3}},
        r"unknown env keyword\(s\) \['n_robot'\]",
    ),
    (
        {"policies": [{"name": "random", "env": {"comm_range": [0.4, -1.0]}}]},
        "comm_range=-1.0 is out of range",
    ),
    ({"policies": [{"name": "random", "env": {"n_robots": 0}}]}, "n_robots=0 is out of range"),
    ({"policies": [{"name": "random", "params": {"bogus": 1}}]}, "bad params"),
    ({"policies": [{"name": "random"}], "maps": {"intervals": {"x": [0.9, 0.1]}}}, "interval 'x'"),
    (
        {"policies": [{"name": "random"}], "maps": {"subsets": ["nobody"]}},
        "unknown subset 'nobody'",
    ),
    ({"policies": [{"name": "random"}], "imports": ["no_such_module_xyz"]}, "cannot import module"),
    ({"policies": [{"name": "random"}], "colour": 1}, r"unknown top-level field\(s\) \['colour'\]"),
    ({"policies": []}, "at least one"),
    (
        {"policies": [{"name": "random"}, {"name": "random", "label": "again"}]},
        "policies 'random' and 'again' run the same episode",
    ),
]


@pytest.mark.parametrize(("data", "message"), BAD, ids=[m.split("'")[0][:24] for _, m in BAD])
def test_bad_spec_fails_before_any_episode(tmp_path: Path, data: dict, message: str) -> None:
    out = tmp_path / "results"
    with pytest.raises(SpecError, match=message):
        run_sweep(spec_from_dict(data), out, workers=1, progress=False)
    assert not out.exists()  # nothing ran, nothing was created


@pytest.mark.parametrize("workers", [0, -2])
def test_bad_worker_count_fails_before_anything(tmp_path: Path, workers: int) -> None:
    out = tmp_path / "results"
    spec = SweepSpec("s", (PolicyEntry("random"),), {"max_cycles": 5}, (0,))
    with pytest.raises(ValueError, match=f"workers={workers} is out of range"):
        run_sweep(spec, out, workers=workers, progress=False)
    assert not out.exists()


def _sentinel_dataset(root: Path) -> dict[Path, bytes]:
    spec = SweepSpec("s", (PolicyEntry("random", env={"n_robots": 2}),), {"max_cycles": 5}, (0,))
    run_sweep(spec, root, workers=1, progress=False)
    return {p: p.read_bytes() for p in root.rglob("*") if p.is_file()}


def test_bad_spec_leaves_existing_dataset_untouched(tmp_path: Path) -> None:
    root = tmp_path / "results"
    before = _sentinel_dataset(root)
    bad = spec_from_dict({"policies": [{"name": "random", "env": {"rho_a": 2.0}}]})
    with pytest.raises(SpecError, match="rho_a=2.0"):
        run_sweep(bad, root, workers=1, progress=False)
    after = {p: p.read_bytes() for p in root.rglob("*") if p.is_file()}
    assert after == before


def test_results_path_that_is_a_file(tmp_path: Path) -> None:
    f = tmp_path / "results"
    f.write_text("not a folder")
    spec = SweepSpec("s", (PolicyEntry("random"),), {"max_cycles": 5}, (0,))
    with pytest.raises(ResultsError, match="is not a folder"):
        run_sweep(spec, f, workers=1, progress=False)
    assert f.read_text() == "not a folder"


def test_unreadable_row_file_stops_the_sweep(tmp_path: Path) -> None:
    root = tmp_path / "results"
    before = _sentinel_dataset(root)
    junk = root / "rows" / "deadbeef.parquet"
    junk.write_bytes(b"this is not parquet")
    spec = SweepSpec("s", (PolicyEntry("random", env={"n_robots": 3}),), {"max_cycles": 5}, (0,))
    with pytest.raises(ResultsError, match="deadbeef.parquet cannot be read"):
        run_sweep(spec, root, workers=1, progress=False)
    assert junk.read_bytes() == b"this is not parquet"
    for p, data in before.items():
        assert p.read_bytes() == data
    assert (
        len(list((root / "rows").iterdir()))
        == len([p for p in before if p.parent.name == "rows"]) + 1
    )


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores file permissions")
def test_unwritable_results_folder(tmp_path: Path) -> None:
    root = tmp_path / "results"
    _sentinel_dataset(root)
    (root / "rows").chmod(0o500)
    try:
        spec = SweepSpec(
            "s", (PolicyEntry("random", env={"n_robots": 3}),), {"max_cycles": 5}, (0,)
        )
        with pytest.raises(ResultsError, match="not writable"):
            run_sweep(spec, root, workers=1, progress=False)
    finally:
        (root / "rows").chmod(0o700)


def test_plot_on_a_folder_without_rows(tmp_path: Path) -> None:
    with pytest.raises(ResultsError, match="is not a results folder"):
        ResultsDir(tmp_path)


def test_maps_flag_copies_spec() -> None:
    spec = SweepSpec("s", (PolicyEntry("random"),), maps=MapSpec())
    on = spec.with_maps(True)
    assert on.maps.enabled and not spec.maps.enabled
    assert [t.key for t in on.tasks()] == [t.key for t in spec.tasks()]



def test_learned_policy_params_are_checked_before_any_episode(tmp_path: Path) -> None:
    out = tmp_path / "results"
    typo = {"policies": [{"name": "learned", "params": {"pth": "model.zip"}}]}
    with pytest.raises(SpecError, match="pth"):
        run_sweep(spec_from_dict(typo), out, workers=1, progress=False)
    missing = {"policies": [{"name": "learned", "params": {"path": str(tmp_path / "no.zip")}}]}
    with pytest.raises(SpecError, match="not a file"):
        run_sweep(spec_from_dict(missing), out, workers=1, progress=False)
    assert not out.exists()


def test_a_learned_policy_s_key_follows_its_model_and_the_config_beside_it(
    tmp_path: Path,
) -> None:
    model = tmp_path / "run" / "model.zip"
    model.parent.mkdir()
    model.write_bytes(b"weights v1")
    config = model.parent / "config.toml"
    config.write_text("[wrapper]\ndecision_period = 10\n")
    params = {"path": str(model)}
    first = config_hash("learned", params, {}, 0)
    config.write_text("[wrapper]\ndecision_period = 3\n")  # another policy, same weights
    second = config_hash("learned", params, {}, 0)
    assert second != first
    model.write_bytes(b"weights v2")  # retrained into the same path
    assert config_hash("learned", params, {}, 0) not in (first, second)
    # An explicit config is a file param of its own: hashed as such.
    explicit = {"path": str(model), "config": str(config)}
    assert config_hash("learned", explicit, {}, 0) != config_hash("learned", params, {}, 0)
