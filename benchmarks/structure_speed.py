"""Env ticks per second before and after the structure refactor, measured in one run.

Compares the package at commit ``8e24b39`` (before the task layer, the
constants module and the scenarios) with the current working tree, on this
machine, in one run of this script:

- the old tree is exported with ``git archive 8e24b39 | tar -x`` into a
  temporary folder; the main working tree is only read;
- each side is assembled the same way into its own ``pkgroot/swarm_decision_env``
  (the package folder with ``baselines/`` and ``training/`` copied inside it,
  as the installed package maps them), because the editable install would
  otherwise resolve the subpackages to the working tree;
- every measurement is a fresh ``python -c`` subprocess with that ``pkgroot``
  first on ``sys.path`` (and as ``PYTHONPATH``), its own ``NUMBA_CACHE_DIR``
  per tree, and a temporary folder as working directory; it asserts (and
  reports) that every ``swarm_decision_env`` module it loaded lies in that
  tree, runs an untimed warm-up episode (numba kernels are loaded there), then
  times the case. Before the timed rounds, one untimed child per tree runs
  every case's warm-up, the two side by side, to compile the kernels into that
  tree's cache.

Cases (``--quick``: fewer and shorter):

- scripted: ``env.reset_batch`` / ``policy.reset`` and then
  ``env.step_batch(policy.act(obs))`` until the episode ends (consensus or
  ``max_cycles``), for Division of Labor at N = 20 and N = 150 (both
  ``physics="pymunk"`` and ``physics="fast"``) and Stigmergy at N = 60, with
  ``max_cycles=1500``; a case whose episodes end early runs several seeds so
  that enough ticks are timed;
- dict API: ``env.step`` with random action dicts (spaces seeded, drawn before
  the timer) at N = 20 for 300 ticks.

Rounds interleave the trees (old, new, old, new, ... for each case), so that
load from other processes hits both alike; each figure is the median over
``--repeats`` rounds of ticks per wall-clock second (printed next to the
ratio of the medians: each round's ratio, the ratio of the fastest rounds and
that of the medians of ticks per process CPU second). The script also says
whether each case's episode results (ticks to the end and the final
``episode`` info, keys that only the new tree has left out) are identical
between the trees.

Usage: ``python benchmarks/structure_speed.py [--repeats 3] [--quick] [--old 8e24b39]``
(``--quick`` takes about a minute, the default a few minutes on two cores).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

OLD_COMMIT = "8e24b39"
REPO = Path(__file__).resolve().parent.parent
# (subpackage, folder in the tree): mirrors [tool.setuptools.package-dir] of pyproject.toml.
SUBPACKAGES = (("baselines", "baselines"), ("training", "training"))


@dataclass(frozen=True)
class Case:
    """One timed workload, run the same way in both trees."""

    label: str
    kind: str  # "scripted" (batch API with a policy) or "dict" (random action dicts)
    n: int
    max_cycles: int
    policy: str = ""
    physics: str = "pymunk"
    episodes: int = 1  # seeds 0 .. episodes - 1, timed together
    warmup_cycles: int = 200


FULL_CASES = (
    Case("DoL N=20 pymunk", "scripted", 20, 1500, "division_of_labor", episodes=6),
    Case("DoL N=150 pymunk", "scripted", 150, 1500, "division_of_labor"),
    Case("DoL N=150 fast", "scripted", 150, 1500, "division_of_labor", physics="fast"),
    Case("Stigmergy N=60 pymunk", "scripted", 60, 1500, "stigmergy", episodes=4),
    Case("dict API N=20 random", "dict", 20, 300, warmup_cycles=50),
)
QUICK_CASES = (
    Case("DoL N=20 pymunk", "scripted", 20, 1500, "division_of_labor", episodes=2),
    Case("Stigmergy N=60 pymunk", "scripted", 60, 400, "stigmergy"),
    Case("dict API N=20 random", "dict", 20, 100, warmup_cycles=20),
)

# Runs in the child: argv[1] is a JSON object {"root": pkgroot, "case": Case fields,
# "prime": []}, or with "prime" a list of cases to warm up (and nothing timed).
CHILD = r"""
import hashlib, json, os, sys, time
args = json.loads(sys.argv[1])
root = os.path.realpath(args["root"])
sys.path.insert(0, root)
import numpy as np
import swarm_decision_env
import swarm_decision_env.baselines
from swarm_decision_env.baselines import make
from swarm_decision_env.env import SwarmDecisionEnv

def inside(path):
    return path is not None and os.path.realpath(path).startswith(root + os.sep)

def check_imports():
    files = {name: getattr(mod, "__file__", None) for name, mod in list(sys.modules.items())
             if name == "swarm_decision_env" or name.startswith("swarm_decision_env.")}
    stray = {name: f for name, f in files.items() if f is not None and not inside(f)}
    assert not stray, f"modules outside {root}: {stray}"
    assert inside(swarm_decision_env.__file__), swarm_decision_env.__file__
    assert inside(swarm_decision_env.baselines.__file__), swarm_decision_env.baselines.__file__
    return {"package": swarm_decision_env.__file__,
            "baselines": swarm_decision_env.baselines.__file__, "modules": len(files)}

def plain(value):
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)

def scripted(case, seed, cycles):
    env = SwarmDecisionEnv(n_robots=case["n"], max_cycles=cycles, physics=case["physics"])
    policy = make(case["policy"])
    step = env.reset_batch(seed=seed)
    policy.reset(env.possible_agents, env.layout, seed=seed)
    ticks = 0
    while step.episode is None:
        step = env.step_batch(policy.act(step.observations))
        ticks += 1
    return ticks, step.episode

def dict_episode(case, seed, cycles):
    env = SwarmDecisionEnv(n_robots=case["n"], max_cycles=cycles)
    env.reset(seed=seed)
    for i, agent in enumerate(env.possible_agents):
        env.action_space(agent).seed(seed * 100_003 + i)
    actions = [{a: env.action_space(a).sample() for a in env.possible_agents}
               for _ in range(cycles)]
    start, cpu = time.perf_counter(), time.process_time()
    ticks, obs, infos = 0, None, None
    while env.agents:
        obs, _, _, _, infos = env.step(actions[ticks])
        ticks += 1
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    digest = hashlib.sha256()
    for agent in env.possible_agents:
        digest.update(np.ascontiguousarray(obs[agent]).tobytes())
    episode = dict(infos[env.possible_agents[0]].get("episode") or {})
    episode["final_observation_sha256"] = digest.hexdigest()
    return ticks, episode, wall, cpu

def warm_up(case):
    # untimed: the numba kernels are compiled (or loaded from the cache) here
    if case["kind"] == "scripted":
        scripted(case, 1000, case["warmup_cycles"])
    else:
        dict_episode(case, 1000, case["warmup_cycles"])

if args["prime"]:  # fill this tree's numba cache for every case, time nothing
    for case in args["prime"]:
        warm_up(case)
    print("RESULT " + json.dumps({"check": check_imports()}))
    sys.exit(0)
case = args["case"]
warm_up(case)
if case["kind"] == "scripted":
    results = []
    start, cpu = time.perf_counter(), time.process_time()
    for seed in range(case["episodes"]):
        results.append(scripted(case, seed, case["max_cycles"]))
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
else:
    ticks, episode, wall, cpu = dict_episode(case, 0, case["max_cycles"])
    results = [(ticks, episode)]
check = check_imports()
print("RESULT " + json.dumps({
    "ticks": sum(t for t, _ in results), "wall": wall, "cpu": cpu, "check": check,
    "episodes": [{"ticks": t, "episode": plain(e)} for t, e in results],
}))
"""


def build_pkgroot(tree: Path, dest: Path) -> Path:
    """Assemble ``dest/swarm_decision_env`` from ``tree`` as the installed package maps it."""
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    package = dest / "swarm_decision_env"
    shutil.copytree(tree / "swarm_decision_env", package, ignore=ignore)
    for sub, folder in SUBPACKAGES:
        if (package / sub).exists():
            raise RuntimeError(f"{tree}: swarm_decision_env/{sub} would shadow {folder}/")
        shutil.copytree(tree / folder, package / sub, ignore=ignore)
    return dest


def export_old(commit: str, dest: Path) -> Path:
    """Extract ``commit``'s tree into ``dest`` with ``git archive | tar -x``."""
    dest.mkdir(parents=True)
    archive = subprocess.Popen(["git", "-C", str(REPO), "archive", commit], stdout=subprocess.PIPE)
    subprocess.run(["tar", "-x", "-C", str(dest)], stdin=archive.stdout, check=True)
    assert archive.stdout is not None
    archive.stdout.close()
    if archive.wait() != 0:
        raise RuntimeError(f"git archive {commit} failed")
    return dest


def git(*args: str) -> str:
    """Output of a read-only git command in the repository."""
    return subprocess.run(
        ["git", "-C", str(REPO), *args], check=True, capture_output=True, text=True
    ).stdout.strip()


def start_child(
    root: Path, cache: Path, workdir: Path, case: Case | None, prime: tuple[Case, ...] = ()
) -> subprocess.Popen[str]:
    """Start a fresh interpreter on the package under ``root`` that times ``case``.

    With ``prime`` instead, it only runs those cases' warm-ups (fills the numba cache).
    """
    env = dict(os.environ, PYTHONPATH=str(root), NUMBA_CACHE_DIR=str(cache))
    payload = json.dumps({
        "root": str(root), "case": asdict(case) if case else None,
        "prime": [asdict(c) for c in prime],
    })  # fmt: skip
    return subprocess.Popen(
        [sys.executable, "-c", CHILD, payload], cwd=workdir, env=env,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def finish_child(proc: subprocess.Popen[str], what: str) -> dict[str, Any]:
    """Wait for a child of :func:`start_child` and return its parsed result."""
    stdout, stderr = proc.communicate()
    lines = [line for line in stdout.splitlines() if line.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"{what} failed (exit {proc.returncode}):\n{stderr[-4000:]}")
    return json.loads(lines[-1][len("RESULT ") :])


def run_child(root: Path, cache: Path, workdir: Path, case: Case) -> dict[str, Any]:
    """Time ``case`` in a fresh interpreter on the package under ``root``."""
    proc = start_child(root, cache, workdir, case)
    return finish_child(proc, f"{case.label} on {root}")


def same(a: Any, b: Any) -> bool:
    """Equality of JSON values in which NaN equals NaN."""
    if isinstance(a, float) and isinstance(b, float):
        return a == b or (math.isnan(a) and math.isnan(b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    return type(a) is type(b) and a == b


def compare_episodes(old: list[dict[str, Any]], new: list[dict[str, Any]]) -> tuple[bool, str]:
    """Whether the trees' episodes match: ticks and the old tree's ``episode`` keys."""
    if len(old) != len(new):
        return False, f"{len(old)} vs {len(new)} episodes"
    notes = []
    for seed, (o, n) in enumerate(zip(old, new, strict=True)):
        if o["ticks"] != n["ticks"]:
            notes.append(f"seed {seed}: ticks {o['ticks']} vs {n['ticks']}")
        missing = sorted(set(o["episode"]) - set(n["episode"]))
        if missing:
            notes.append(f"seed {seed}: new tree lacks {missing}")
        for key in sorted(set(o["episode"]) & set(n["episode"])):
            if not same(o["episode"][key], n["episode"][key]):
                notes.append(f"seed {seed}: {key} {o['episode'][key]!r} vs {n['episode'][key]!r}")
    return not notes, "; ".join(notes)


def main() -> None:
    """Build both trees, time the cases interleaved and print the comparison."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3, help="interleaved rounds per case")
    parser.add_argument("--quick", action="store_true", help="fewer, shorter cases (~1 min)")
    parser.add_argument("--old", default=OLD_COMMIT, help="commit of the 'before' tree")
    args = parser.parse_args()
    cases = QUICK_CASES if args.quick else FULL_CASES
    old_subject = git("log", "-1", "--format=%h %s", args.old)
    head = git("rev-parse", "--short", "HEAD")
    dirty = git("status", "--porcelain", "--", "swarm_decision_env", "baselines", "training")
    with tempfile.TemporaryDirectory(prefix="structure_speed_") as tmp_name:
        tmp = Path(tmp_name)
        roots = {
            "old": build_pkgroot(export_old(args.old, tmp / "old_src"), tmp / "old_pkgroot"),
            "new": build_pkgroot(REPO, tmp / "new_pkgroot"),
        }
        caches = {tree: tmp / f"numba_cache_{tree}" for tree in roots}
        workdir = tmp / "cwd"
        workdir.mkdir()
        results: dict[tuple[str, str], list[dict[str, Any]]] = {}
        print(f"load average at start (1, 5, 15 min): {os.getloadavg()}", flush=True)
        begin = time.perf_counter()
        print("  compiling both trees' numba kernels (untimed, side by side) ...", flush=True)
        priming = {t: start_child(roots[t], caches[t], workdir, None, cases) for t in roots}
        checks = {t: finish_child(p, f"warm-up of the {t} tree")["check"]
                  for t, p in priming.items()}  # fmt: skip
        print(f"  ... done in {time.perf_counter() - begin:.0f} s", flush=True)
        for r in range(args.repeats):
            for case in cases:
                for tree in ("old", "new"):
                    res = run_child(roots[tree], caches[tree], workdir, case)
                    results.setdefault((case.label, tree), []).append(res)
                    print(
                        f"  round {r + 1}/{args.repeats} {case.label:<22} {tree}: "
                        f"{res['ticks'] / res['wall']:8.0f} ticks/s "
                        f"({time.perf_counter() - begin:.0f} s)",
                        flush=True,
                    )
        load_end = os.getloadavg()
        for (_, tree), runs in results.items():  # every child checked its imports
            assert all(run["check"]["package"].startswith(str(roots[tree])) for run in runs)

    print()
    print(
        f"Structure refactor, env ticks per second: old = {old_subject}; new = working tree "
        f"(HEAD {head}{', with uncommitted changes in the package' if dirty else ''})."
    )
    print(
        "Both trees were measured in the same run on this machine, interleaved "
        f"(old, new) per case for {args.repeats} rounds, each in a fresh subprocess "
        "after an untimed warm-up episode; figures are medians of ticks per wall-clock "
        "second (one core); 'of best' is the ratio of the fastest rounds, 'CPU' that of "
        "the medians of ticks per process CPU second. Quote the ratios, not the absolute "
        "figures."
    )
    for tree, check in checks.items():
        print(
            f"import check ({tree}): swarm_decision_env from {check['package']}, baselines "
            f"from {check['baselines']}, all {check['modules']} loaded swarm_decision_env "
            "modules inside that tree: OK"
        )
    print()
    print(
        "| case | ticks timed | old ticks/s | new ticks/s | new/old | per-round new/old "
        "| new/old of best | new/old CPU | episodes identical |"
    )
    print("| --- | ---: | ---: | ---: | ---: | --- | ---: | ---: | --- |")
    notes = []
    for case in cases:
        old, new = results[(case.label, "old")], results[(case.label, "new")]
        rate = {tree: [x["ticks"] / x["wall"] for x in runs] for tree, runs in
                (("old", old), ("new", new))}  # fmt: skip
        cpu = {tree: [x["ticks"] / x["cpu"] for x in runs] for tree, runs in
               (("old", old), ("new", new))}  # fmt: skip
        old_med, new_med = statistics.median(rate["old"]), statistics.median(rate["new"])
        rounds = ", ".join(f"{n / o:.2f}" for o, n in zip(rate["old"], rate["new"], strict=True))
        best_ratio = max(rate["new"]) / max(rate["old"])
        cpu_ratio = statistics.median(cpu["new"]) / statistics.median(cpu["old"])
        identical, detail = compare_episodes(old[0]["episodes"], new[0]["episodes"])
        ticks = "/".join(sorted({str(x["ticks"]) for x in old + new}))
        seeds = f" ({case.episodes} episodes)" if case.episodes > 1 else ""
        print(
            f"| {case.label} | {ticks}{seeds} | {old_med:.0f} | {new_med:.0f} "
            f"| {new_med / old_med:.3f} | {rounds} | {best_ratio:.3f} | {cpu_ratio:.3f} "
            f"| {'yes' if identical else 'NO'} |"
        )
        if not identical:
            notes.append(f"{case.label}: {detail}")
    if notes:
        print("\nEpisode differences (old vs new):")
        for note in notes:
            print(f"- {note}")
    print(
        "\nIdentical: the same ticks to the end and the same final episode info "
        "(keys only the new tree has, e.g. 'scenario', left out); for the dict case also "
        "the same final observations."
    )
    print(f"load average at end (1, 5, 15 min): {load_end}")


if __name__ == "__main__":
    main()
