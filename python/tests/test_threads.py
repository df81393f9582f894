"""Plans release the GIL; Ctrl-C stops them early and leaves no file."""

import os
import signal
import threading
import time

import pytest

import sightline


@pytest.fixture(scope="module")
def big_part():
    """The cup at 1 mm (about 64 k points): its plan takes a few seconds."""
    return sightline.prepare(sightline.example_mesh("cup"), delta="1mm")


def test_other_threads_run_during_a_plan(big_part):
    count = 0
    stop = threading.Event()

    def spin():
        nonlocal count
        while not stop.is_set():
            count += 1
            time.sleep(0.001)

    t = threading.Thread(target=spin)
    t.start()
    before = time.perf_counter()
    try:
        sightline.plan(big_part, refine=10, coverage=0.8)
    finally:
        stop.set()
        t.join()
    elapsed = time.perf_counter() - before
    # a thread that sleeps 1 ms per step makes hundreds of steps per second unless blocked
    assert count > 100 * elapsed, (count, elapsed)


def test_interrupt_stops_a_plan_and_writes_nothing(big_part, tmp_path):
    out = tmp_path / "plan.json"
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        sightline.plan(big_part, output=out, refine=40)
    stopped = time.perf_counter() - start
    timer.join()
    assert stopped < 0.3 + 1.5, stopped
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


def test_progress_callback_error_cancels(big_part):
    def progress(message):
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        sightline.plan(big_part, progress=progress)
