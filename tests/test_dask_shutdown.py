"""The LocalClusters made by the population study close quietly.

``distributed`` has a shutdown race: a closing worker closes its own connection pool while a
heartbeat is in flight, and logs "Failed to communicate with scheduler during heartbeat." at
ERROR with a traceback (dask/distributed#9032, #7192). It made
``test_population_cli_is_quiet_and_summarises`` fail once in CI (stop 28) after a study
whose every person was solved. ``studies.monte_carlo.ClosingHeartbeatFilter`` drops that one
message from a closing worker; these tests check that it drops nothing else, and that the
workers of a LocalCluster from ``dask_client`` carry it (and a user's cluster does not get it).
"""

from __future__ import annotations

import logging
import types

import pytest

from topp_human.studies import monte_carlo as MC


def _record(msg, level=logging.ERROR, name="distributed.worker"):
    return logging.LogRecord(name, level, "worker.py", 1206, msg, None, None)


class _Worker:
    """A stand-in with the one attribute the filter reads (a Status-like enum member)."""

    def __init__(self, status):
        self.status = types.SimpleNamespace(name=status)


STATUSES = [
    *("undefined", "created", "init", "starting", "running", "paused", "stopping", "stopped"),
    *("closing", "closing_gracefully", "closed", "failed", "dont_reply"),
]


@pytest.mark.parametrize("status", STATUSES)
def test_the_heartbeat_race_is_dropped_only_from_a_closing_worker(status):
    worker = _Worker(status)
    filt = MC._ClosingHeartbeat(worker)
    kept = filt.filter(_record(MC.HEARTBEAT_RACE))
    assert kept is (status not in {"closing", "closing_gracefully", "closed"})
    # every other message passes, whatever the state
    for msg in ("Unexpected exception during heartbeat. Closing worker.",
                "Failed to communicate with scheduler during heartbeat",  # not the same text
                "Worker stream died during communication: %s"):  # fmt: skip
        assert filt.filter(_record(msg)) is True


def test_a_collected_worker_drops_the_race_only():
    """A worker already garbage-collected is gone (its process is ending): the race is dropped,
    nothing else."""
    filt = MC._ClosingHeartbeat(_Worker("running"))  # the only reference dies here
    assert filt.filter(_record(MC.HEARTBEAT_RACE)) is False
    assert filt.filter(_record("Worker stream died during communication: %s")) is True


def test_the_closing_states_are_distributed_status_names():
    """CLOSING names members of distributed's Status (a renamed member would make the filter
    drop nothing, silently)."""
    core = pytest.importorskip("distributed.core")
    names = {s.name for s in core.Status}
    assert MC.CLOSING <= names
    assert set(STATUSES) == names  # the parametrisation above covers every state


def test_the_message_is_the_one_distributed_logs():
    """The dropped text is, character for character, what distributed.worker logs (read from
    its source, so an upgrade that rewords it makes this fail rather than the filter go
    quiet)."""
    worker = pytest.importorskip("distributed.worker")
    import inspect

    src = inspect.getsource(worker.Worker.heartbeat)
    assert f'logger.exception("{MC.HEARTBEAT_RACE}")' in src


def test_a_local_cluster_carries_the_filter_and_a_users_does_not():
    """dask_client(None, 1) installs the plugin on its worker (checked inside the worker
    process); passing that client back as the user's scheduler registers nothing more."""
    pytest.importorskip("distributed")

    def filters(dask_worker):
        return [type(f).__name__ for f in logging.getLogger("distributed.worker").filters]

    def passes_while_running(dask_worker):
        rec = logging.LogRecord("distributed.worker", logging.ERROR, "", 0, MC.HEARTBEAT_RACE,
                                None, None)  # fmt: skip
        return dask_worker.status.name, logging.getLogger("distributed.worker").filter(rec)

    client, cluster = MC.dask_client(None, 1)
    try:
        assert list(client.run(filters).values()) == [["_ClosingHeartbeat"]]
        assert list(client.run(passes_while_running).values()) == [("running", True)]
        same, none = MC.dask_client(client, None)  # a user's client: taken as it is
        assert same is client and none is None
        assert list(client.run(filters).values()) == [["_ClosingHeartbeat"]]
    finally:
        client.close()
        cluster.close()
