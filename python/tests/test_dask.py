"""Campaigns on dask.distributed: the gathered results are the single-machine call's, byte for
byte, whatever the worker count and the split; a cache keeps finished shards."""

import json
import os

import pytest

import silentrun as sr

distributed = pytest.importorskip("dask.distributed")
import silentrun.dask as srd  # noqa: E402
from conftest import RANDOM, SMALL, folder_bytes, run_cli  # noqa: E402


@pytest.fixture(scope="module", params=[1, 3], ids=["1-worker", "3-workers"])
def client(request):
    cluster = distributed.LocalCluster(
        n_workers=request.param, threads_per_worker=1, processes=False, dashboard_address=None
    )
    with distributed.Client(cluster) as c:
        yield c
    cluster.close()


def test_compare_on_dask_is_the_single_machine_compare(client, cli, tmp_path):
    whole = sr.compare(RANDOM, runs=4, seed=3, strategies="potential-field,guided", optimal=True)
    for shards in (None, 3):
        c = srd.compare(client, RANDOM, runs=4, seed=3, strategies="potential-field,guided", optimal=True, shards=shards)
        assert c.report == whole.report and c.optimal == whole.optimal
        c.write(tmp_path / f"dask-{shards}")
    run_cli(cli, "compare", str(RANDOM), "--runs", "4", "--seed", "3", "--strategies", "potential-field,guided",
            "--optimal", "--out", str(tmp_path / "cli"))
    for name in ("compare.json", "compare.md", "optimal.json", "scenario.toml", "manifest.json"):
        for shards in (None, 3):
            got = (tmp_path / f"dask-{shards}" / name).read_bytes()
            assert got == (tmp_path / "cli" / name).read_bytes(), f"{name}, shards={shards}"


def test_finished_shards_are_not_recomputed(client, tmp_path):
    cache = tmp_path / "cache"
    first = srd.compare(client, RANDOM, runs=3, seed=4, strategies="minimum-energy", cache=cache)
    kept = sorted(os.listdir(cache))
    assert len(kept) == 3 and all(k.endswith(".json") for k in kept)
    # A shard kept on disk is used as it is: change its numbers and the compare shows them.
    path = cache / kept[0]
    doc = json.loads(path.read_text())
    key, text = doc["work"][0]
    outcome = json.loads(text)
    outcome["fleet"]["collisions"] = 99
    doc["work"][0] = [key, json.dumps(outcome)]
    path.write_text(json.dumps(doc))
    again = srd.compare(client, RANDOM, runs=3, seed=4, strategies="minimum-energy", cache=cache)
    assert again.report["summary"][0]["collisions_total"] == 99 + first.report["summary"][0]["collisions_total"]
    # Another experiment does not read this one's shards.
    other = srd.compare(client, RANDOM, runs=3, seed=5, strategies="minimum-energy", cache=cache)
    assert other.report["seed"] == 5 and len(os.listdir(cache)) == 6


def test_sweep_on_dask_is_the_single_machine_sweep(client, tmp_path):
    axes = {"planner.w_exposure": [100, 1000], "planner.goal_gain": [0.5, 2]}
    whole = sr.sweep(axes, RANDOM, runs=2)
    d = srd.sweep(client, axes, RANDOM, runs=2)
    whole.write(tmp_path / "whole")
    d.write(tmp_path / "dask")
    for name in ("sweep.json", "sweep.csv", "scenario.toml"):
        assert (tmp_path / "dask" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


def test_bad_splits_are_refused(client):
    with pytest.raises(sr.SilentrunError, match="shards must be 1 to runs"):
        srd.compare(client, RANDOM, runs=2, shards=3)
    with pytest.raises(sr.SilentrunError, match="runs must be at least 1"):
        srd.compare(client, RANDOM, runs=0)


def test_two_worker_processes_twenty_runs_and_a_killed_worker(cli, tmp_path):
    """The acceptance campaign: 2 worker processes, 20 runs, one worker killed (SIGKILL) while the
    campaign runs; dask reschedules its tasks and the result is still the CLI's compare.json."""
    import signal
    import threading
    import time

    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    result = {}
    with distributed.Client(cluster) as client:
        def campaign():
            result["c"] = srd.compare(client, RANDOM, runs=20, seed=2, strategies="potential-field,guided")

        t = threading.Thread(target=campaign)
        t.start()
        # Kill a worker once it is busy with a shard.
        deadline = time.time() + 60
        while time.time() < deadline and not any(client.processing().values()):
            time.sleep(0.05)
        pids = client.run(os.getpid)
        os.kill(next(iter(pids.values())), signal.SIGKILL)
        t.join(timeout=600)
        assert "c" in result, "the campaign did not finish after a worker was killed"
    cluster.close()
    result["c"].write(tmp_path / "dask")
    run_cli(cli, "compare", str(RANDOM), "--runs", "20", "--seed", "2", "--strategies", "potential-field,guided",
            "--out", str(tmp_path / "cli"))
    assert (tmp_path / "dask" / "compare.json").read_bytes() == (tmp_path / "cli" / "compare.json").read_bytes()


def test_the_table_is_compare_md_s_numbers():
    c = sr.compare(RANDOM, runs=2, seed=1)
    t = c.table
    assert list(t.columns) == sr.strategies() and t.index[0] == "arrival rate"
    for s in c.report["summary"]:
        assert t.loc["arrival rate", s["strategy"]] == s["arrival_rate"]
        assert t.loc["sensor detections per run", s["strategy"]] == s["detections"]["mean"]
    assert t.loc["paper: exposure per vehicle (E·m)", "potential-field"] == 3400


def test_a_dask_compare_writes_the_figures_of_compare_plots(client, cli, tmp_path):
    args = ["--runs", "2", "--seed", "6", "--strategies", "minimum-energy"]
    run_cli(cli, "compare", str(SMALL), *args, "--plots", "--out", str(tmp_path / "cli"))
    c = srd.compare(client, SMALL, runs=2, seed=6, strategies="minimum-energy")
    c.write(tmp_path / "dask", plots=True)
    assert folder_bytes(tmp_path / "dask") == folder_bytes(tmp_path / "cli")
