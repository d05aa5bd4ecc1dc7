import csv
import sys

import numpy as np
import pytest

import pathstop
from cli_files import write_map_inputs
from pathstop.cli import main
from pathstop.cli_map import NOT_SAFETY_RATED, parse_overrides
from toy_robots import PlanarArm, blended_ptp, limits_3axis, quintic


@pytest.fixture()
def files(tmp_path):
    program, limits = blended_ptp(), limits_3axis()
    program_path, limits_path = write_map_inputs(tmp_path, program, limits, time_column=True)
    return program, limits, program_path, limits_path


def test_map_command_writes_map_summary_and_plot(files, tmp_path, capsys):
    program, limits, program_path, limits_path = files
    out, png = tmp_path / "out" / "map.csv", tmp_path / "out" / "map.png"
    code = main(
        [
            "map",
            str(program_path),
            "--limits",
            str(limits_path),
            "--out",
            str(out),
            "--override",
            "0.5,1.0",
            "--every",
            "20",
            "--plot",
            str(png),
            "--workers",
            "2",
            "--no-progress",
        ]
    )
    assert code == 0
    printed = capsys.readouterr().out
    assert "Annex-B-style summary" in printed and NOT_SAFETY_RATED in printed
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # the CSV holds exactly the API's maps, bit for bit
    maps = [
        pathstop.stop_map(program, limits, triggers=range(1, n, 20), speed_override=r, workers=1)
        for r, n in ((0.5, 2 * program.shape[0] - 1), (1.0, program.shape[0]))
    ]
    with out.open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == sum(m.n_triggers for m in maps)
    expected = [(m, i) for m in maps for i in range(m.n_triggers)]
    for row, (stop_map, i) in zip(rows, expected):
        assert float(row["speed_override"]) == stop_map.speed_override
        assert int(row["trigger"]) == stop_map.triggers[i]
        assert row["status"] == stop_map.status[i].value
        assert float(row["stop_time [s]"]) == stop_map.stop_time[i]
        for axis in range(3):
            assert (
                float(row[f"joint_distance_A{axis + 1} [rad]"]) == stop_map.joint_distance[i, axis]
            )
            assert float(row[f"stop_position_A{axis + 1} [rad]"]) == stop_map.stop_position[i, axis]
        assert "tcp_distance [m]" not in row
    summary = (tmp_path / "out" / "map-annex-b.csv").read_text()
    assert summary == f"# {NOT_SAFETY_RATED}\n" + pathstop.annex_b_summary(maps).to_csv()


def test_progress_bar_goes_to_stderr(files, tmp_path, capsys):
    pytest.importorskip("tqdm")
    _, _, program_path, limits_path = files
    code = main(
        [
            "map",
            str(program_path),
            "--limits",
            str(limits_path),
            "--out",
            str(tmp_path / "m.csv"),
            "--every",
            "50",
            "--workers",
            "1",
        ]
    )
    assert code == 0
    assert "stop map" in capsys.readouterr().err


def test_without_tqdm_the_map_runs_silently(files, tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    _, _, program_path, limits_path = files
    code = main(
        [
            "map",
            str(program_path),
            "--limits",
            str(limits_path),
            "--out",
            str(tmp_path / "m.csv"),
            "--every",
            "50",
            "--workers",
            "1",
        ]
    )
    assert code == 0
    assert capsys.readouterr().err == ""


def test_malformed_limits_file_is_reported_with_line_and_column(files, tmp_path, capsys):
    _, _, program_path, _ = files
    bad = tmp_path / "bad.json"
    bad.write_text('{"units": {"acceleration": "rad/s^2"},\n "max_jerk": [1, 2,, 3]}')
    code = main(["map", str(program_path), "--limits", str(bad), "--out", str(tmp_path / "m.csv")])
    assert code == 2
    assert f"{bad}:2:" in capsys.readouterr().err


def test_bad_program_cell_is_reported_with_line_and_column(files, tmp_path, capsys):
    _, _, _, limits_path = files
    bad = tmp_path / "bad.csv"
    bad.write_text("A1,A2,A3\n0,0,0\n0,zero,0\n")
    code = main(["map", str(bad), "--limits", str(limits_path), "--out", str(tmp_path / "m.csv")])
    assert code == 2
    assert f"{bad}:3:3: cannot read 'zero' as a number" in capsys.readouterr().err


def test_axis_count_mismatch_and_missing_limits(files, tmp_path, capsys):
    _, _, _, limits_path = files
    two = tmp_path / "two.csv"
    two.write_text("0,0\n0.1,0.1\n0.2,0.2\n")
    assert (
        main(["map", str(two), "--limits", str(limits_path), "--out", str(tmp_path / "m.csv")]) == 2
    )
    assert "limits for 3 axes" in capsys.readouterr().err
    assert main(["map", str(two), "--out", str(tmp_path / "m.csv")]) == 2
    assert "--limits is required" in capsys.readouterr().err


def test_override_parsing():
    assert parse_overrides("0.33,0.66,1.0") == [0.33, 0.66, 1.0]
    assert parse_overrides("33%, 66 %,100%") == [0.33, 0.66, 1.0]
    for bad in ("0", "1.5", "fast", "0.5,,1"):
        with pytest.raises(pathstop.InvalidInputError, match="--override"):
            parse_overrides(bad)


def kr16_program():
    home = np.radians([0.0, -74.49, 105.20, 0.0, 59.29, 0.0])
    t = np.arange(300) * 0.004
    delta = np.radians([20.0, 10.0, -10.0, 15.0, 10.0, 20.0])
    return home + delta * quintic((t - 0.04) / 1.0)[:, None]


def test_robot_kr16_adds_tcp_columns_with_the_bundled_limits(tmp_path, capsys):
    program = tmp_path / "kr16.npy"
    np.save(program, kr16_program())
    out = tmp_path / "kr16.csv"
    code = main(
        [
            "map",
            str(program),
            "--robot",
            "kr16",
            "--out",
            str(out),
            "--every",
            "25",
            "--plot",
            str(tmp_path / "kr16.png"),
            "--no-progress",
        ]
    )
    assert code == 0, capsys.readouterr().err
    with out.open() as handle:
        rows = list(csv.DictReader(handle))
    distances = [float(row["tcp_distance [m]"]) for row in rows]
    assert all(np.isfinite(distances)) and max(distances) > 0.0


def test_plot_with_kinematics_has_the_tcp_panels(tmp_path):
    pytest.importorskip("matplotlib")
    from pathstop.stop_map_plot import plot_stop_maps

    program, limits = blended_ptp(), limits_3axis()
    maps = [
        pathstop.stop_map(
            program,
            limits,
            triggers=range(1, int(479 / r), 9),
            kinematics=PlanarArm(),
            speed_override=r,
            workers=1,
        )
        for r in (1.0, 0.5)
    ]
    figure = plot_stop_maps(maps, tmp_path / "map.png")
    titles = [ax.get_title() for ax in figure.axes]
    assert any("TCP path" in title for title in titles)
    assert any("TCP stopping distance" in title for title in titles)
    assert (tmp_path / "map.png").read_bytes()[:4] == b"\x89PNG"
    without = plot_stop_maps(pathstop.stop_map(program, limits, triggers=[5, 50], workers=1))
    assert len(without.axes) == 2


def test_missing_extras_say_which_to_install(tmp_path, monkeypatch):
    from pathstop.input_files import read_limits
    from pathstop.stop_map_plot import plot_stop_maps

    program, limits = blended_ptp(), limits_3axis()
    stop_map = pathstop.stop_map(program, limits, triggers=[5], workers=1)
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    monkeypatch.setitem(sys.modules, "matplotlib.backends.backend_agg", None)
    with pytest.raises(pathstop.MissingExtraError, match=r"pathstop\[plot\]"):
        plot_stop_maps(stop_map)
    monkeypatch.setitem(sys.modules, "yaml", None)
    path = tmp_path / "l.yaml"
    path.write_text("units: {}\n")
    with pytest.raises(pathstop.MissingExtraError, match=r"pathstop\[yaml\]"):
        read_limits(path)


def test_robot_kr16_equals_the_api_with_kr16(tmp_path, capsys):
    program = tmp_path / "kr16.npy"
    np.save(program, kr16_program())
    out = tmp_path / "kr16.csv"
    code = main(
        ["map", str(program), "--robot", "kr16", "--out", str(out), "--every", "25"]
        + ["--workers", "1", "--no-progress"]
    )
    assert code == 0, capsys.readouterr().err
    with out.open() as handle:
        rows = list(csv.DictReader(handle))
    bundled = pathstop.cli_map._bundled_limits(None)
    expected = pathstop.stop_map(
        kr16_program(), bundled, triggers=range(1, 300, 25), kinematics=pathstop.KR16(), workers=1
    )
    assert [float(r["tcp_distance [m]"]) for r in rows] == expected.tcp_distance.tolist()
    assert [float(r["max_tcp_deviation [m]"]) for r in rows] == expected.max_tcp_deviation.tolist()
    printed = capsys.readouterr().out
    assert "TCP distance [mm]" in printed and "mm at the TCP" in printed


def test_robot_without_a_name_lists_the_built_in_robots(capsys):
    assert main(["map", "--robot"]) == 0
    printed = capsys.readouterr().out
    assert "kr16" in printed and "KUKA KR 16-2" in printed and "--urdf FILE --tip LINK" in printed
    assert main(["map", "p.csv", "--robot", "ur5", "--out", "m.csv"]) == 2
    assert "unknown robot 'ur5'; available: kr16" in capsys.readouterr().err
