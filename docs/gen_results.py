"""Publish the recorded benchmark results as pages of the docs site.

Run by the ``gen-files`` plugin of ``mkdocs build``. ``benchmarks/RESULTS.md`` (written by
``make bench``) becomes ``benchmark-results.md`` with its plots, and the reports of the other
sweeps in ``benchmarks/results/`` (each written by the command named at its top) become pages
under ``results/``, so the tables the docs show are the ones the benchmark wrote: nothing is
copied by hand.
"""

from __future__ import annotations

import re
from pathlib import Path

import mkdocs_gen_files

ROOT = Path(__file__).resolve().parent.parent
BENCHMARKS = ROOT / "benchmarks"
REPORTS = {
    "space.md": "The physical space: every stop",
    "onpath_optimum.md": "Shortest on-path stops with hindsight",
    "ablation.md": "Ablation of ali",
    "stop_map.md": "Stop-map benchmark",
    "mutation.md": "Mutation testing of the verdict modules",
    "speed.md": "Speed override on the corpus",
    "speed-timing.md": "Cost of a cycle under a speed override",
    "core-spike.md": "One compiled core from one source: the kernel spike",
    "curve-between-samples.md": "The C2 curve between the samples",
}


def _page(text: str, title: str, source: str) -> str:
    """The report with ``title`` as its heading and a line naming the file it comes from."""
    body = re.sub(r"\A# .*\n", "", text)
    return f"# {title}\n\n*Generated from `{source}`.*\n{body}"


def main() -> None:
    """Write the result pages and copy the plots they show."""
    results = BENCHMARKS / "RESULTS.md"
    with mkdocs_gen_files.open("benchmark-results.md", "w") as page:
        page.write(
            _page(results.read_text(encoding="utf-8"), "Benchmark results", "benchmarks/RESULTS.md")
        )
    mkdocs_gen_files.set_edit_path("benchmark-results.md", "../benchmarks/RESULTS.md")
    for image in sorted(BENCHMARKS.glob("*.png")):
        with mkdocs_gen_files.open(image.name, "wb") as copy:
            copy.write(image.read_bytes())
    for name, title in REPORTS.items():
        path = BENCHMARKS / "results" / name
        if not path.is_file():
            continue
        with mkdocs_gen_files.open(f"results/{name}", "w") as page:
            page.write(_page(path.read_text(encoding="utf-8"), title, f"benchmarks/results/{name}"))


if __name__ in {"<run_path>", "__main__"}:  # run by mkdocs-gen-files; importable by tests
    main()
