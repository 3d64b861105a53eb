"""The compute pool: work runs in forked worker processes; at the deadline the worker is killed (the
work stops for real) and a fresh one takes the next task."""

from __future__ import annotations

import os
import threading
import time

import pytest

from converter.limits import LimitExceeded
from server.compute import ComputePool
from server.errors import ApiError


def pid_and_context(context, tag):
    return os.getpid(), context, tag


def sleep_then(context, seconds, path):
    time.sleep(seconds)
    with open(path, "w") as f:  # only reached when the work was not stopped
        f.write("finished")
    return "late"


def too_big(context):
    raise LimitExceeded("max_output_values", 10, 99, "too big", "smaller")


def refused(context):
    raise ApiError.one(400, "no", code="nope")


def broken(context):
    raise ZeroDivisionError("x")


def big_answer(context, n):
    return b"x" * n


@pytest.fixture()
def pool():
    p = ComputePool(2, 1, timeout=1.0, context={"dictionary": "loaded"})
    yield p
    p.close()


def test_tasks_run_in_another_process_with_the_context(pool):
    pid, context, tag = pool.run(pid_and_context, "a")
    assert pid != os.getpid() and context == {"dictionary": "loaded"} and tag == "a"
    assert pool.run(pid_and_context, "b")[0] == pid  # the worker is reused
    assert len(pool.run(big_answer, 5_000_000)) == 5_000_000


def test_the_deadline_kills_the_work(pool, tmp_path):
    pid = pool.run(pid_and_context, "a")[0]
    marker = tmp_path / "done"
    t0 = time.monotonic()
    with pytest.raises(ApiError) as err:
        pool.run(sleep_then, 3.0, str(marker))
    assert err.value.status == 503 and err.value.errors[0]["code"] == "timeout"
    assert time.monotonic() - t0 < 2.5 and pool.killed == 1
    assert not os.path.exists(f"/proc/{pid}") or open(f"/proc/{pid}/stat").read().split()[2] == "Z"
    time.sleep(3.0)
    assert not marker.exists()  # the work did not go on after the answer
    assert pool.run(pid_and_context, "c")[0] != pid  # a fresh worker


def test_errors_come_back_as_answers(pool):
    with pytest.raises(ApiError) as err:
        pool.run(too_big)
    assert err.value.status == 413 and err.value.errors[0]["field"] == "max_output_values"
    with pytest.raises(ApiError) as err:
        pool.run(refused)
    assert err.value.status == 400 and err.value.errors[0]["code"] == "nope"
    with pytest.raises(RuntimeError, match="ZeroDivisionError"):
        pool.run(broken)
    assert pool.run(pid_and_context, "d")[2] == "d"


def test_saturation_is_a_503(tmp_path):
    pool = ComputePool(1, 0, timeout=2.0)
    try:
        t = threading.Thread(target=lambda: pool.run(sleep_then, 0.5, str(tmp_path / "a")))
        t.start()
        time.sleep(0.2)
        with pytest.raises(ApiError) as err:
            pool.run(pid_and_context, "x")
        assert err.value.errors[0]["code"] == "busy"
        t.join()
        assert pool.run(pid_and_context, "y")[2] == "y"
    finally:
        pool.close()


def test_close_stops_every_worker():
    pool = ComputePool(2, 0, timeout=5.0)
    pid = pool.run(pid_and_context, "a")[0]
    pool.close()
    time.sleep(0.2)
    assert not os.path.exists(f"/proc/{pid}") or open(f"/proc/{pid}/stat").read().split()[2] == "Z"
