"""stop_map on any concurrent.futures.Executor, a Dask cluster's among them, and the CLI's
``--scheduler``: the same rows, bit for bit, as in one process."""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

import pytest

import pathstop
import pathstop.cli_map
from cli_files import write_map_inputs
from pathstop.cli import main
from toy_robots import blended_ptp, limits_3axis

FIELDS = ("stop_steps", "stop_time", "joint_distance", "stop_position", "max_jerk_ratio")


def _same_rows(a: pathstop.StopMap, b: pathstop.StopMap) -> None:
    assert a.triggers.tolist() == b.triggers.tolist()
    assert a.status == b.status
    for name in FIELDS:
        assert getattr(a, name).tobytes() == getattr(b, name).tobytes(), name


@pytest.fixture(scope="module")
def program():
    return blended_ptp(), limits_3axis()


@pytest.fixture(scope="module")
def alone(program):
    q, limits = program
    return pathstop.stop_map(q, limits, triggers=range(5, 300, 7), workers=1)


@pytest.mark.parametrize("pool", [ThreadPoolExecutor, ProcessPoolExecutor])
def test_a_standard_library_executor_gives_the_rows_of_one_process(program, alone, pool):
    q, limits = program
    seen = []
    with pool(max_workers=2) as executor:
        mapped = pathstop.stop_map(
            q, limits, triggers=range(5, 300, 7), executor=executor, progress=seen.append
        )
        # the executor is the caller's: still usable afterwards
        assert executor.submit(sum, [1, 2]).result() == 3
    _same_rows(mapped, alone)
    assert sum(seen) == alone.n_triggers and len(seen) > 1


def test_something_that_is_no_executor_is_refused(program):
    q, limits = program
    with pytest.raises(pathstop.InvalidInputError, match="concurrent.futures.Executor"):
        pathstop.stop_map(q, limits, triggers=[5], executor=object())  # type: ignore[arg-type]


def test_a_dask_cluster_gives_the_rows_of_one_process(program, alone):
    distributed = pytest.importorskip("distributed")
    q, limits = program
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        mapped = pathstop.stop_map(
            q, limits, triggers=range(5, 300, 7), executor=client.get_executor()
        )
    _same_rows(mapped, alone)


@pytest.fixture()
def files(program, tmp_path):
    program_path, limits_path = write_map_inputs(tmp_path, *program)
    return ["map", str(program_path), "--limits", str(limits_path), "--no-progress"]


def test_the_cli_runs_a_map_on_a_dask_scheduler(files, tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    args = [*files, "--every", "40"]
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    ) as cluster:
        address = cluster.scheduler_address
        assert main([*args, "--out", str(tmp_path / "dask.csv"), "--scheduler", address]) == 0
    assert main([*args, "--out", str(tmp_path / "local.csv"), "--workers", "1"]) == 0
    capsys.readouterr()
    dask_rows = (tmp_path / "dask.csv").read_text()
    assert dask_rows == (tmp_path / "local.csv").read_text()
    assert dask_rows.count("\n") > 5


def test_no_scheduler_at_the_address_is_a_clear_error(files, tmp_path, capsys, monkeypatch):
    pytest.importorskip("distributed")
    monkeypatch.setattr(pathstop.cli_map, "SCHEDULER_TIMEOUT", 0.5)
    out = str(tmp_path / "m.csv")
    assert main([*files, "--out", out, "--scheduler", "tcp://127.0.0.1:9"]) != 0
    assert "no Dask scheduler answers at 'tcp://127.0.0.1:9'" in capsys.readouterr().err
