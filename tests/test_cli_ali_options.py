"""``pathstop map --ali-options``: the options of ``ali`` from the command line."""

from __future__ import annotations

import csv
import io

import pytest

import pathstop
from cli_files import write_map_inputs
from pathstop.cli import main
from pathstop.cli_map import parse_ali_options
from toy_robots import blended_ptp, limits_3axis


def test_options_are_read_by_name_with_their_types():
    assert parse_ali_options(None) is None
    options = parse_ali_options(" arrival_credit = 0 , viable_depth=8,final_share=0.8")
    assert options == pathstop.AliOptions(arrival_credit=0.0, viable_depth=8, final_share=0.8)
    assert type(options.viable_depth) is int


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("speed=1", "'speed=1' is not NAME=VALUE with NAME one of final_share"),
        ("final_share", "'final_share' is not NAME=VALUE"),
        ("viable_depth=2.5", "cannot read '2.5' of viable_depth"),
        ("final_share=x", "cannot read 'x' of final_share"),
        ("final_share=2", r"AliOptions.final_share must lie in \(0.0, 1.0\], got 2.0"),
    ],
)
def test_a_bad_option_is_named(text, message):
    with pytest.raises(pathstop.InvalidInputError, match=message):
        parse_ali_options(text)


def test_the_map_runs_with_the_options_as_the_api_does(tmp_path, capsys):
    q, limits = blended_ptp(), limits_3axis()
    program, limits_file = write_map_inputs(tmp_path, q, limits)
    args = ["map", str(program), "--limits", str(limits_file), "--every", "25", "--no-progress"]
    args += ["--workers", "1"]
    assert main([*args, "--out", str(tmp_path / "default.csv")]) == 0
    assert (
        main([*args, "--out", str(tmp_path / "slow.csv"), "--ali-options", "final_share=0.5"]) == 0
    )
    assert main([*args, "--out", str(tmp_path / "x.csv"), "--method", "dpi",
                 "--ali-options", "final_share=0.5"]) != 0  # fmt: skip
    assert "method 'dpi' takes no options" in capsys.readouterr().err
    default = (tmp_path / "default.csv").read_text()
    slow = (tmp_path / "slow.csv").read_text()
    assert default != slow
    options = pathstop.AliOptions(final_share=0.5)
    mapped = pathstop.stop_map(q, limits, range(1, q.shape[0], 25), workers=1, options=options)
    rows = [row for row in csv.DictReader(io.StringIO(slow)) if row["trigger"][:1].isdigit()]
    assert [int(row["trigger"]) for row in rows] == mapped.triggers.tolist()
    assert [int(row["stop_steps"]) for row in rows] == mapped.stop_steps.tolist()
