"""The command line as a newcomer meets it (issue 11): help with only the core package,
help text and defaults on every flag, one ``--set`` format, a clear word on a missing extra."""

from __future__ import annotations

import argparse
import subprocess
import sys

import pytest

from swarm_decision_env.cli.app import MODULE_EXTRAS, build_parser, main
from swarm_decision_env.cli.values import parse_sets, parse_value

COMMANDS = ["run", "compare", "sweep", "plot", "report", "train", "train-compare"]
# Run the command line with every extra's modules made unimportable.
CORE_ONLY = f"""
import importlib.abc, sys
BLOCKED = {sorted(MODULE_EXTRAS)!r}
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"No module named {{name!r}}", name=name)
        return None
sys.meta_path.insert(0, Block())
from swarm_decision_env.cli.app import main
sys.exit(main(sys.argv[1:]))
"""


def _core_only(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-c", CORE_ONLY, *argv], capture_output=True, text=True, timeout=120
    )


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("command", COMMANDS)
def test_help_works_with_only_the_core_package(command: str) -> None:
    done = _core_only(command, "--help")
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: swarm-decision " + command)


def test_every_command_is_listed_in_the_tests() -> None:
    assert sorted(_subparsers()) == sorted(COMMANDS)


@pytest.mark.parametrize(
    ("argv", "extra"),
    [
        (["plot", "results"], "study"),
        (["report", "results"], "study"),
        (["train", "--total-timesteps", "10"], "train"),
    ],
)
def test_a_missing_extra_is_named(argv: list[str], extra: str) -> None:
    done = _core_only(*argv)
    assert done.returncode == 2
    assert f"pip install 'swarm-decision-env[{extra}]'" in done.stderr
    assert "Traceback" not in done.stderr


@pytest.mark.parametrize("command", COMMANDS)
def test_every_flag_has_help_and_shows_its_default(command: str) -> None:
    sub = _subparsers()[command]
    text = sub.format_help()
    for action in sub._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        assert action.help, f"{command} {action.option_strings or action.dest}: no help text"
        shown = action.default not in (None, False, []) and action.option_strings
        if shown:
            assert f"(default: {action.default}" in " ".join(text.split()), (
                f"{command} {action.option_strings}: default {action.default!r} not shown"
            )


def test_set_takes_toml_values() -> None:
    assert parse_sets(["n_robots=12", "floor=tiles", "floor2=\"tiles\"", "rho=[0.9, 0.1]",
                       "flag=true", "loss=0.1"]) == {  # fmt: skip
        "n_robots": 12, "floor": "tiles", "floor2": "tiles", "rho": [0.9, 0.1],
        "flag": True, "loss": 0.1,
    }  # fmt: skip
    assert parse_value("1e-3") == pytest.approx(1e-3)
    with pytest.raises(ValueError, match="KEY=VALUE"):
        parse_sets(["n_robots"])


def test_run_and_compare_take_set(capsys: pytest.CaptureFixture[str]) -> None:
    argv = ["run", "-s", "stigmergy", "-n", "6", "--set", "max_cycles=30", "--json"]
    assert main(argv) == 0
    assert '"ticks": 30' in capsys.readouterr().out
    assert main(["run", "--set", "rho_a=2.0"]) == 2
    assert "rho_a" in capsys.readouterr().err
    assert main(["compare", "--set", "nonsense"]) == 2
    assert "KEY=VALUE" in capsys.readouterr().err


def test_a_damaged_kernel_cache_gets_an_error_line_with_the_folder_to_remove(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    import argparse
    import pickle

    from swarm_decision_env.cli import app as cli_module

    # A frame in numba's cache loader, where numba unpickles its index files.
    code = compile("def load():\n    raise pickle.UnpicklingError('pickle data was truncated')\n",
                   "/site-packages/numba/core/caching.py", "exec")  # fmt: skip
    namespace: dict = {"pickle": pickle, "__name__": "numba.core.caching"}
    exec(code, namespace)  # noqa: S102 - a fake frame, our own code

    def broken(args: argparse.Namespace) -> int:
        namespace["load"]()
        return 0

    parser = argparse.ArgumentParser()
    parser.set_defaults(func=broken, command="run")
    monkeypatch.setattr(cli_module, "build_parser", lambda: parser)
    monkeypatch.setenv("NUMBA_CACHE_DIR", "/cache/folder")
    assert cli_module.main([]) == 2
    err = capsys.readouterr().err
    assert "cache looks damaged" in err and "remove /cache/folder" in err

    def other(args: argparse.Namespace) -> int:
        raise pickle.UnpicklingError("not from the cache")

    parser.set_defaults(func=other)
    with pytest.raises(pickle.UnpicklingError):  # not numba's: raised as it is
        cli_module.main([])
