"""Write the score of ``make mutate`` and its surviving mutants into a results file.

Run by ``make mutate`` after ``mutmut run``: ``python -m benchmarks.mutation_report OUT MUTMUT
SECONDS``. The generated block sits between two markers in ``OUT``; the hand-written
classification of the survivors around it is kept. A survivor not named in that text is marked
with ``*`` (not yet classified).
"""

from __future__ import annotations

import datetime
import json
import re
import subprocess
import sys
from importlib.metadata import version
from pathlib import Path

BEGIN, END = "<!-- BEGIN make mutate -->", "<!-- END make mutate -->"
KILLED = {"killed", "timeout"}  # a mutant that loops until the timeout is caught too


def _results(mutmut: str) -> dict[str, list[tuple[str, str]]]:
    lines = subprocess.run(
        [mutmut, "results", "--all", "true"], capture_output=True, text=True, check=True
    ).stdout.splitlines()
    modules: dict[str, list[tuple[str, str]]] = {}
    for line in lines:
        if ": " not in line:
            continue
        name, status = line.strip().rsplit(": ", 1)
        module = name.split("__mutmut_")[0].rsplit(".", 1)[0]
        modules.setdefault(module, []).append((name, status))
    return modules


# all the diffs in one process of mutmut's own interpreter, the same text as `mutmut show NAME`
# (one `mutmut show` per survivor takes about a second each)
_DIFFS = """
import json, sys
from mutmut.mutation.diff_apply import find_mutant, get_diff_for_mutant
names = json.load(sys.stdin)
print(json.dumps({n: get_diff_for_mutant(n, path=find_mutant(n).path) for n in names}))
"""


def _diffs(mutmut: str, names: list[str]) -> dict[str, str]:
    python = Path(mutmut).with_name("python")
    try:
        done = subprocess.run(
            [str(python), "-c", _DIFFS],
            input=json.dumps(names),
            capture_output=True,
            text=True,
            check=True,
        )
        diffs = json.loads(done.stdout.splitlines()[-1])
        if isinstance(diffs, dict) and set(diffs) == set(names):
            return diffs
    except (OSError, IndexError, ValueError, subprocess.CalledProcessError):
        pass
    # fall back to one `mutmut show` per mutant
    return {
        name: subprocess.run([mutmut, "show", name], capture_output=True, text=True).stdout
        for name in names
    }


def _change(diff: str) -> str:
    rows = [
        d[1:].strip() for d in diff.splitlines() if d[:1] in "-+" and d[:3] not in ("---", "+++")
    ]
    return " -> ".join(rows)[:200]


def report(out: Path, mutmut: str, seconds: str) -> str:
    """Rewrite the generated block of ``out``; return the overall score line."""
    modules = _results(mutmut)
    text = out.read_text() if out.exists() else ""
    if BEGIN in text and END in text:
        before, after = text.split(BEGIN)[0], text.split(END)[1]
    else:
        before = "# Mutation testing of the verdict modules\n\n"
        after = "\n\n## Classification of the survivors\n"
    hand = before + after
    block = [
        BEGIN,
        "",
        f"Run of {datetime.date.today()}: mutmut {version('mutmut')}, {seconds} s wall time.",
        "",
        "| module | killed | survived | no tests | other | total | killed % |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    killed_all = total_all = 0
    for module in sorted(modules):
        statuses = [s for _, s in modules[module]]
        killed, total = sum(s in KILLED for s in statuses), len(statuses)
        survived, untested = statuses.count("survived"), statuses.count("no tests")
        killed_all, total_all = killed_all + killed, total_all + total
        block.append(
            f"| `{module}` | {killed} | {survived} | {untested} | "
            f"{total - killed - survived - untested} | {total} | {100 * killed / total:.1f} |"
        )
    score = 100 * killed_all / max(total_all, 1)
    block += [
        f"| **all** | {killed_all} | | | | {total_all} | **{score:.1f}** |",
        "",
        "Mutants not killed (`mutmut show NAME` shows each; * = not yet classified below):",
        "",
    ]
    survivors = [
        (name, status)
        for module in sorted(modules)
        for name, status in modules[module]
        if status not in KILLED
    ]
    diffs = _diffs(mutmut, [name for name, _ in survivors])
    for name, status in survivors:
        # the whole name: `..._mutmut_1` is not classified by a note on `..._mutmut_12`
        mark = "" if re.search(re.escape(name) + r"(?!\d)", hand) else " *"
        block.append(f"- `{name}` ({status}){mark}: `{_change(diffs[name])}`")
    block += ["", END]
    out.write_text(before + "\n".join(block) + after)
    return f"killed {killed_all}/{total_all} ({score:.1f} %)"


if __name__ == "__main__":
    print(report(Path(sys.argv[1]), sys.argv[2], sys.argv[3]))
