"""Do two checkouts simulate the same hops? Bit for bit, hop by hop, over seeded runs of several policies.

    MUJOCO_GL=egl python benchmarks/compare_hops.py OTHER_TREE [--hops 40]

Records, in a fresh process per tree (each importing its own packages), the action, observation,
reward, every numeric ``info`` value both trees report and the physics step count of every hop of:
six policies x (paper, ultra or braking) x seeds 0 and 1 for ``--hops`` hops, and TMM over the whole
paper profile for seeds 0-2; then prints how many hops are identical. Why: a change meant to leave the
physics alone (a faster loop, a refactor) must leave every hop as it was, not just the golden few.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

THIS_TREE = Path(__file__).resolve().parent.parent
CASES = [
    (profile, policy, seed)
    for profile, policy in [
        ("paper", "tmm"), ("ultra", "hmm"), ("braking", "tmm"), ("ultra", "numerical"), ("paper", "raibert"),
        ("braking", "table"),
    ]
    for seed in (0, 1)
]
WHOLE_PROFILE_CASES = [("paper", "tmm", seed) for seed in (0, 1, 2)]


def record(hops: int, out: Path) -> None:
    """Write this process's hops (of the tree first on ``sys.path``) as JSON to ``out``."""
    from golden_hops import play

    runs = {}
    for (profile, name, seed), budget in [(c, hops) for c in CASES] + [(c, 10_000) for c in WHOLE_PROFILE_CASES]:
        runs[f"{profile}-{name}-{seed}-{budget}"] = [
            {"action": [float(a) for a in action], "obs": [float(o) for o in obs], "reward": reward,
             "info": {k: float(v) for k, v in info.items() if isinstance(v, (int, float)) and not isinstance(v, bool)},
             "termination": info["termination"], "steps": env.sim.physics_steps}
            for env, action, obs, reward, info in play(profile, name, budget, seed)
        ]
    out.write_text(json.dumps(runs))


def _same(a: float, b: float) -> bool:
    return a == b or (math.isnan(a) and math.isnan(b))


def hop_matches(mine: dict, theirs: dict) -> bool:
    """Equal in everything both recorded (a key only one tree reports, e.g. a new info value, is skipped)."""
    common = mine["info"].keys() & theirs["info"].keys()
    return (
        mine["action"] == theirs["action"]
        and all(_same(a, b) for a, b in zip(mine["obs"], theirs["obs"], strict=True))
        and _same(mine["reward"], theirs["reward"])
        and mine["termination"] == theirs["termination"]
        and mine["steps"] == theirs["steps"]
        and all(_same(mine["info"][k], theirs["info"][k]) for k in common)
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other_tree", type=Path, help="the checkout to compare with (e.g. a git worktree)")
    parser.add_argument("--hops", type=int, default=40, help="hops per run of the six-policy cases")
    parser.add_argument("--record", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.record is not None:
        sys.path.insert(0, os.environ.get("PYTHONPATH", str(THIS_TREE)))
        record(args.hops, args.record)
        return 0
    recorded = []
    with tempfile.TemporaryDirectory() as folder:
        for tree in (THIS_TREE, args.other_tree.resolve()):
            out = Path(folder) / f"{len(recorded)}.json"
            command = [sys.executable, str(Path(__file__).resolve()), ".", "--hops", str(args.hops)]
            command += ["--record", str(out)]
            # The tree first on the path: its packages, not the installed ones, are the ones recorded.
            subprocess.run(command, check=True, env={**os.environ, "PYTHONPATH": str(tree)})
            recorded.append(json.loads(out.read_text()))
    mine, theirs = recorded
    same = different = 0
    for case, rows in theirs.items():
        pairs = list(zip(mine[case], rows, strict=False))  # a length difference is counted below
        matches = [hop_matches(a, b) for a, b in pairs]
        same += sum(matches)
        different += len(matches) - sum(matches) + abs(len(mine[case]) - len(rows))
        if not all(matches) or len(mine[case]) != len(rows):
            first = matches.index(False) if not all(matches) else len(pairs)
            print(f"{case}: first different hop {first}")
    print(f"{same} hops identical, {different} different, over {len(theirs)} runs")
    return 0 if different == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
