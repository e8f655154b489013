"""The Dask executor's lifetime: a campaign handed an entered executor runs on that
cluster (its workers' designs warm), not on a second one started and closed inside it."""

from __future__ import annotations

import math
import os

import pytest

from petrel_ctrl import campaign as cp
from petrel_ctrl.errors import CampaignError

pytestmark = pytest.mark.slow

TEXT = """
name = "tiny"
description = "a test campaign"
samples = 1
seed = 3
controllers = ["pid"]
duration = 10.0
[[scenario]]
name = "cruise_depth_step"
[scenario.vary]
depth_step = [0.0, 10.0]
"""


def test_a_campaign_runs_on_the_cluster_it_is_handed(tmp_path):
    c = cp.loads_campaign(TEXT, origin="tiny.toml")
    with cp.DaskExecutor(workers=2) as ex:
        client = ex.client
        pids = sorted(client.run(os.getpid).values())
        for k in range(2):
            run = cp.run_campaign(c, tmp_path / f"r{k}", ex, progress=False)
            assert run.ran == 1 and run.statuses == {"ok": 1}
            # the same client, still open, on the same two worker processes
            assert ex.client is client and ex.workers == 2
            assert sorted(client.run(os.getpid).values()) == pids
    assert ex.client is None and ex.cluster is None  # closed by the outer exit only


def test_a_failed_connection_is_not_taken_for_an_entered_executor():
    """Entering again after a refused connection tries again (and fails again), rather
    than returning an executor with no client."""
    ex = cp.DaskExecutor(address="tcp://127.0.0.1:9", connect_timeout_s=1.0)
    for _ in range(2):
        with pytest.raises(CampaignError, match=r"--scheduler 'tcp://127\.0\.0\.1:9': cannot connect"):
            with ex:
                pass


@pytest.mark.parametrize("timeout", [0.0, -1.0, math.inf, math.nan, True, "10s"])
def test_a_connect_timeout_that_is_not_a_time_is_refused(timeout):
    with pytest.raises(CampaignError, match=r"^connect_timeout_s = .*: expected a positive, finite time \[s\]$"):
        cp.DaskExecutor(address="tcp://127.0.0.1:9", connect_timeout_s=timeout)


@pytest.mark.parametrize("address", ["notanaddress", "tcp://", "::"])
def test_a_scheduler_that_is_not_an_address_is_named(address):
    # distributed's own ValueError used to escape as a traceback
    with pytest.raises(CampaignError, match=r"--scheduler .*: not a scheduler address"):
        with cp.DaskExecutor(address=address):
            pass
