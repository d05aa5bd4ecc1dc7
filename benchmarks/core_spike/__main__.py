"""Build the kernels with Cython in a temporary directory, check their bits, time them.

Then the same for a module of the package compiled as it is: ``pathstop/speed_change.py``,
untouched (Cython's pure-Python mode reads its annotations), swapped in for the change of speed
of ``Stopper``, on random speed events of the corpus: the same commands bit for bit, and the
cost of a cycle that changes the speed.

Run: ``python -m benchmarks.core_spike [--out PATH]`` (needs Cython, the ``bench`` extra, and a
C compiler; default output ``benchmarks/results/core-spike.md``). About a minute.
"""

from __future__ import annotations

import argparse
import hashlib
import importlib.util
import platform
import random
import shutil
import subprocess
import sys
import tempfile
import timeit
from array import array
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from benchmarks.report import table, write_report

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent / "results"
KERNELS = ("kernel_lists", "kernel_typed", "kernel_arrays", "kernel_flat")
ROUNDS = 7
CALLS = 2000
N_AXES = 6

_SETUP = """
from setuptools import Extension, setup
from Cython.Build import cythonize
names = {names!r}
extensions = [Extension("compiled_" + name, ["compiled_" + name + ".py"],
                        extra_compile_args=["-O2", "-ffp-contract=off"]) for name in names]
setup(ext_modules=cythonize(extensions, language_level=3, quiet=True),
      script_args=["build_ext", "--inplace", "-q"])
"""


def _load(name: str, path: Path) -> ModuleType:
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _build(work: Path) -> dict[str, ModuleType]:
    for name in KERNELS:
        shutil.copy(HERE / f"{name}.py", work / f"compiled_{name}.py")
    (work / "setup_kernels.py").write_text(_SETUP.format(names=KERNELS))
    subprocess.run([sys.executable, "setup_kernels.py"], cwd=work, check=True,
                   capture_output=True)  # fmt: skip
    built = {}
    for name in KERNELS:
        (so,) = work.glob(f"compiled_{name}*.so")
        built[name] = _load(f"compiled_{name}", so)
    return built


MODULE_SEQUENCES = 40
"""Random speed-event sequences the module compiled as it is runs on (seed 1)."""


def _build_module(work: Path) -> ModuleType:
    """``pathstop/speed_change.py`` as it is, compiled."""
    import pathstop.speed_change

    shutil.copy(pathstop.speed_change.__file__, work / "compiled_speed_change.py")
    (work / "setup_module.py").write_text(_SETUP.format(names=("speed_change",)))
    subprocess.run([sys.executable, "setup_module.py"], cwd=work, check=True,
                   capture_output=True)  # fmt: skip
    (so,) = work.glob("compiled_speed_change*.so")
    return _load("compiled_speed_change", so)


def _changing_cycles(change: type) -> tuple[list[float], str]:
    """Seconds of each ``update`` that changes the speed, and a digest of every command."""
    import pathstop.stopper
    from benchmarks.speed import random_events
    from benchmarks.speed_timing import ali_cycles
    from pathstop import corpus

    original = pathstop.stopper.SpeedChange
    pathstop.stopper.SpeedChange = change  # type: ignore[misc]
    digest = hashlib.sha256()
    times: dict[str, list[float]] = {"changing": [], "held": [], "braking": [], "following": []}
    rng = np.random.default_rng(1)
    try:
        for case in corpus.generate(MODULE_SEQUENCES, seed=1):
            events = dict(random_events(rng, case.q_desired.shape[0]))
            ali_cycles(case.q_desired, case.limits, events, times, digest)
    finally:
        pathstop.stopper.SpeedChange = original  # type: ignore[misc]
    return times["changing"], digest.hexdigest()


def _inputs() -> tuple[tuple[Any, ...], tuple[Any, ...], tuple[Any, ...]]:
    """A segment and a command history whose feasible ``t`` ends at 0.4 on the last axis."""
    rng = random.Random(1)
    seg = tuple([rng.uniform(-1.0, 1.0) for _ in range(N_AXES)] for _ in range(6))

    def at(s: float) -> list[float]:
        return [a + s * (b + s * (c + s * (d + s * (e + s * f)))) for a, b, c, d, e, f in zip(*seg)]

    q1, q2, q3 = at(0.0), at(-0.4), at(-0.8)
    v1 = [x - y for x, y in zip(q1, q2)]
    a1 = [(x - y) - (y - z) for x, y, z in zip(q1, q2, q3)]
    edge = [(x - y) - v for x, y, v in zip(at(0.4), q1, v1)]
    acc = [1e9] * (N_AXES - 1) + [abs(edge[-1])]  # every axis evaluated, the last one decides
    jerk = [1e9] * N_AXES
    lists = (seg, 0.0, 1.0, q1, v1, a1, acc, jerk)
    arrays = (np.array(seg), 0.0, 1.0, *(np.array(x) for x in (q1, v1, a1, acc, jerk)))
    flat = (array("d", [x for row in seg for x in row]), 0.0, 1.0,
            *(array("d", x) for x in (q1, v1, a1, acc, jerk)))  # fmt: skip
    return lists, arrays, flat


def _time(call: Callable[[], float], calls: int) -> float:
    """Best of ``ROUNDS`` rounds of the best of three repeats [us per call]."""
    best = min(min(timeit.repeat(call, number=calls, repeat=3)) for _ in range(ROUNDS))
    return best / calls * 1e6


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=RESULTS / "core-spike.md")
    args = parser.parse_args(argv)
    lists, arrays, flat = _inputs()
    inputs = {"kernel_arrays": arrays, "kernel_flat": flat}
    plain = {name: _load(f"plain_{name}", HERE / f"{name}.py") for name in KERNELS}
    with tempfile.TemporaryDirectory() as work:
        built = _build(Path(work))
        rows = []
        reference = plain["kernel_lists"].bisect(*lists)
        for name in KERNELS:
            data = inputs.get(name, lists)
            for label, module in (("plain Python", plain[name]), ("compiled", built[name])):
                result = module.bisect(*data)
                same = result == reference
                calls = CALLS if label == "compiled" or name != "kernel_arrays" else CALLS // 10
                micro = _time(lambda m=module, d=data: m.bisect(*d), calls)
                rows.append((name, label, micro, same))
        import pathstop.speed_change

        module = _build_module(Path(work))
        cycles = {
            label: _changing_cycles(change)
            for label, change in (
                ("plain Python", pathstop.speed_change.SpeedChange),
                ("compiled as it is", module.SpeedChange),
            )
        }
    base = rows[0][2]
    from Cython import __version__ as cython_version

    lines = [
        "# One compiled core from one source: the kernel spike",
        "",
        f"`python -m benchmarks.core_spike` ({platform.python_implementation()} "
        f"{platform.python_version()}, Cython {cython_version}, `-O2 -ffp-contract=off`). "
        "The exact check of a step on the curve, inside a 30-halving bisection for the "
        f"nearest feasible `s`, {N_AXES} axes; best of {ROUNDS} rounds, microseconds per "
        "bisection:",
        "",
        *table(
            ("kernel", "run as", "us per bisection", "against the reference", "same bits"),
            (
                (f"`{name}`", label, f"{micro:.2f}", f"{base / micro:.2f} x", same)
                for name, label, micro, same in rows
            ),
        ),  # fmt: skip
        "",
        "## A module compiled as it is",
        "",
        "`pathstop/speed_change.py`, unchanged, compiled by Cython with the same flags and "
        "swapped in for `Stopper`'s change of speed; random speed events "
        f"(`benchmarks.speed.random_events`) on `corpus.generate({MODULE_SEQUENCES}, seed=1)`, "
        "one process. Per `update` that changes the speed:",
        "",
        *table(
            ("change of speed", "cycles", "p50 [us]", "p99 [us]", "same commands"),
            (
                (
                    label,
                    f"{len(times):,}",
                    f"{np.median(times) * 1e6:,.1f}",
                    f"{np.percentile(times, 99) * 1e6:,.1f}",
                    digest == cycles["plain Python"][1],
                )
                for label, (times, digest) in cycles.items()
            ),
        ),  # fmt: skip
    ]
    write_report(lines, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
