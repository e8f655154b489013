"""Fault injection on the campaign results store (campaign.store): a missing part is never
written over, a second writer is refused, corrupt, foreign and duplicated parts are named,
every part shares one schema (pyarrow reads the folder as the store does), and a campaign
killed mid-run and resumed records what an uninterrupted one records."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from petrel_ctrl import campaign as cp
from petrel_ctrl.campaign import store
from petrel_ctrl.errors import CampaignError

TEXT = """
name = "tiny"
description = "a test campaign"
samples = {samples}
seed = 3
controllers = {controllers}
duration = 10.0
[[scenario]]
name = "cruise_depth_step"
[scenario.vary]
depth_step = [0.0, 10.0]
"""
#: what differs between two flights of one case: the machine's, not the code's
TIMING = ("wall_time_s", "median_solve_ms", "max_solve_ms", "build_time_s", "time.")


def _campaign(samples=4, controllers=("pid",)):
    return cp.loads_campaign(TEXT.format(samples=samples, controllers=json.dumps(list(controllers))),
                             origin="tiny.toml")


def _records(folder):
    return [{k: v for k, v in r.items() if not any(t in k for t in TIMING)}
            for r in store.records(cp.read_results(folder)[1])]


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    """The tiny campaign flown whole, one part per run (PID and MPC: two kinds of record)."""
    out = tmp_path_factory.mktemp("whole") / "c"
    cp.run_campaign(_campaign(controllers=("pid", "mpc")), out, progress=False, batch=1)
    return out


def test_every_part_has_the_one_schema_and_pyarrow_reads_the_folder(flown):
    parts = sorted((flown / "runs").glob("part-*.parquet"))
    assert len(parts) == 8
    schemas = [pq.read_schema(p).remove_metadata() for p in parts]
    assert all(s.equals(schemas[0]) for s in schemas)
    # what pandas.read_parquet calls: the folder read as one dataset, no column lost
    direct = pq.read_table(flown / "runs").to_pylist()
    _, table = cp.read_results(flown)
    assert sorted(direct, key=lambda r: r["case_id"]) == store.records(table)
    kinds = {r["case_id"].rsplit("-", 1)[1] for r in direct}
    assert kinds == {"pid", "mpc"}


def test_a_missing_part_is_flown_again_and_no_part_is_written_over(tmp_path):
    out = tmp_path / "c"
    c = _campaign()
    cp.run_campaign(c, out, progress=False, batch=1, limit=3)
    parts = sorted((out / "runs").glob("part-*.parquet"))
    assert [p.name for p in parts] == ["part-00000.parquet", "part-00001.parquet", "part-00002.parquet"]
    lost = pq.read_table(parts[1]).column("case_id").to_pylist()
    kept = parts[2].read_bytes()
    parts[1].unlink()
    run = cp.run_campaign(c, out, progress=False, batch=1, resume=True)
    assert run.skipped == 2 and run.ran == 2  # the lost run and the one never flown
    assert parts[2].read_bytes() == kept      # the old bug wrote the next part over it
    names = sorted(p.name for p in (out / "runs").glob("part-*.parquet"))
    assert names == ["part-00000.parquet", "part-00002.parquet", "part-00003.parquet", "part-00004.parquet"]
    ids = [r["case_id"] for r in cp.store.records(cp.read_results(out)[1])]
    assert len(ids) == len(set(ids)) == 4 and set(lost) <= set(ids)


def test_a_second_writer_is_refused_while_the_first_lives(tmp_path):
    out = tmp_path / "c"
    c = _campaign()
    first = store.ResultStore(out, c.text, c.origin)
    with pytest.raises(CampaignError, match=rf"being written by another campaign run \(pid {os.getpid()} on "):
        store.ResultStore(out, c.text, c.origin, resume=True)
    first.close()
    with store.ResultStore(out, c.text, c.origin, resume=True) as second:
        assert second.done() == set()
    assert not (out / "runs" / ".writer.lock").exists()


def test_the_lock_of_a_killed_writer_is_taken_over(tmp_path):
    out = tmp_path / "c"
    c = _campaign()
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (out / "runs").mkdir(parents=True)
    import socket
    (out / "runs" / ".writer.lock").write_text(json.dumps({"pid": dead.pid, "host": socket.gethostname(),
                                                           "since": time.time()}))
    with store.ResultStore(out, c.text, c.origin, resume=True):
        lock = json.loads((out / "runs" / ".writer.lock").read_text())
        assert lock["pid"] == os.getpid()


def _damage(path, how):
    if how == "truncated":
        path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    elif how == "empty":
        path.write_bytes(b"")
    elif how == "random bytes":
        path.write_bytes(os.urandom(2000))
    elif how == "no case_id":
        t = pq.read_table(path)
        pq.write_table(t.drop(["case_id"]), path)
    elif how == "changed value":
        t = pq.read_table(path)
        i = t.column_names.index("m.depth_rmse_m") if "m.depth_rmse_m" in t.column_names else 1
        col = pa.array([123.0] * len(t), type=pa.float64())
        pq.write_table(t.set_column(i, t.schema.field(i).name, col).replace_schema_metadata(t.schema.metadata), path)
    elif how == "numeric case_id":
        t = pq.read_table(path)
        pq.write_table(t.set_column(t.column_names.index("case_id"), "case_id", pa.array([7] * len(t))), path)


@pytest.mark.parametrize("how, match", [
    ("truncated", "not a readable Parquet part"),
    ("empty", "not a readable Parquet part"),
    ("random bytes", "not a readable Parquet part"),
    ("no case_id", "a part without a case_id column"),
    ("numeric case_id", "its case_id column is int64, not text"),
    ("changed value", "its records fail their checksum"),
])
def test_a_corrupt_part_is_named_by_report_and_by_resume(flown, tmp_path, how, match):
    import shutil

    out = tmp_path / "c"
    shutil.copytree(flown, out)
    part = sorted((out / "runs").glob("part-*.parquet"))[3]
    _damage(part, how)
    with pytest.raises(CampaignError, match=rf"^{part}: {match}"):
        cp.read_results(out)
    with pytest.raises(CampaignError, match=rf"^{part}: {match}"):
        cp.run_campaign(_campaign(controllers=("pid", "mpc")), out, progress=False, resume=True)
    assert not (out / "runs" / ".writer.lock").exists()  # the refused resume let go of the folder


def test_another_campaigns_part_and_a_record_twice_are_refused(flown, tmp_path):
    import shutil

    out = tmp_path / "c"
    shutil.copytree(flown, out)
    other = tmp_path / "other"
    cp.run_campaign(_campaign(samples=2), other, progress=False, batch=4)
    foreign = out / "runs" / "part-00100.parquet"
    shutil.copy(next((other / "runs").glob("part-*.parquet")), foreign)
    with pytest.raises(CampaignError, match=rf"^{foreign}: the records of another campaign"):
        cp.read_results(out)
    twice = out / "runs" / "part-00100.parquet"
    shutil.copy(out / "runs" / "part-00001.parquet", twice)
    with pytest.raises(CampaignError, match=r"^.*part-00100\.parquet: case '.*' is also in part-00001\.parquet"):
        cp.read_results(out)


@pytest.mark.parametrize("text", ["", "{not json", "[1, 2]", '{"origin": "x"}'])
def test_a_broken_campaign_json_is_named(flown, tmp_path, text):
    import shutil

    out = tmp_path / "c"
    shutil.copytree(flown, out)
    (out / "campaign.json").write_text(text)
    with pytest.raises(CampaignError, match=rf"^{out / 'campaign.json'}: "):
        cp.read_results(out)


_KILLABLE = """
import sys
from petrel_ctrl import campaign as cp
c = cp.loads_campaign(sys.argv[2], origin="tiny.toml")
cp.run_campaign(c, sys.argv[1], progress=False, batch=1, resume=True)
"""


@pytest.mark.slow  # a campaign killed with SIGKILL after its second part, then resumed: about 20 s
def test_a_killed_and_resumed_campaign_records_what_an_uninterrupted_one_does(flown, tmp_path):
    out = tmp_path / "c"
    c = _campaign(controllers=("pid", "mpc"))
    proc = subprocess.Popen([sys.executable, "-c", _KILLABLE, str(out), c.text])
    deadline = time.monotonic() + 120
    while len(list((out / "runs").glob("part-*.parquet"))) < 2:
        assert proc.poll() is None and time.monotonic() < deadline, "the campaign ended before it could be killed"
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert (out / "runs" / ".writer.lock").exists()  # the killed writer could not let go
    run = cp.run_campaign(c, out, progress=False, batch=1, resume=True)
    assert run.skipped >= 2 and run.skipped + run.ran == 8
    assert _records(out) == _records(flown)


def test_rewriting_the_runs_leaves_the_users_folders_beside_them(flown, tmp_path):
    import shutil

    out = tmp_path / "c"
    shutil.copytree(flown, out)
    for name in ("runs.new", "runs.old"):  # the names the rewrite once used, and deleted
        (out / name).mkdir()
        (out / name / "mine.txt").write_text("the user's")
    before = _records(out)
    store.rewrite_results(out, store.records(cp.read_results(out)[1]))
    assert _records(out) == before
    assert all((out / n / "mine.txt").read_text() == "the user's" for n in ("runs.new", "runs.old"))
    assert sorted(p.name for p in out.iterdir()) == ["campaign.json", "runs", "runs.new", "runs.old"]
