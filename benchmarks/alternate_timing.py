"""Per-step cost of two builds of pathstop, timed alternately in fresh processes.

A change to the method should not leave ``ali`` slower; on a shared machine one benchmark run
cannot tell a cost from noise, so this times two source trees (each with its compiled core
built in place: ``python setup.py build_ext --inplace``) one after the other, several times.
Each run times ``Stopper.update`` of every braking step of ``pathstop.corpus.generate(300, 0)``
with ``time.perf_counter_ns`` (garbage collector off) and prints p50 and p99 of all steps and
the median of the first braking step.

Run: ``python -m benchmarks.alternate_timing TREE_A TREE_B [--runs 3] [--cases 300]``, where a
tree is a checkout (``git archive REV | tar -x -C DIR``) whose ``src`` holds the package.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

_CHILD = """
import gc, json, sys, time
import numpy as np, pathstop
from pathstop import corpus
tree, n_cases = sys.argv[1], int(sys.argv[2])
assert pathstop.__file__.startswith(tree), pathstop.__file__
times, first = [], []
gc.disable()
for case in corpus.generate(n_cases, seed=0):
    q, trigger = case.q_desired, case.trigger
    stopper = pathstop.Stopper(case.limits)
    start = max(trigger - 5, 0)
    if start > 0:
        stopper.follow(q[:start])
    for k in range(start, trigger):
        stopper.update(q[k])
    stopper.trigger()
    k = trigger
    while stopper.state is not pathstop.StopperState.STOPPED and k < trigger + 3000:
        row = q[min(k, q.shape[0] - 1)]
        t0 = time.perf_counter_ns()
        stopper.update(row)
        dt = time.perf_counter_ns() - t0
        times.append(dt)
        if k == trigger:
            first.append(dt)
        k += 1
gc.enable()
t = np.array(times) / 1e3
print(json.dumps({"tree": tree, "steps": int(t.size), "p50_us": round(float(np.median(t)), 2),
                  "p99_us": round(float(np.quantile(t, 0.99)), 2),
                  "first_step_p50_us": round(float(np.median(first)) / 1e3, 2)}))
"""


def run(tree: str, cases: int) -> dict[str, object]:
    """One timing run of ``tree`` in a fresh process."""
    tree = os.path.abspath(tree)
    env = dict(os.environ, PYTHONPATH=os.path.join(tree, "src"))
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, tree, str(cases)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    return dict(json.loads(out.stdout))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("trees", nargs=2)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--cases", type=int, default=300)
    args = parser.parse_args(argv)
    for _ in range(args.runs):
        for tree in args.trees:
            print(json.dumps(run(tree, args.cases)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
