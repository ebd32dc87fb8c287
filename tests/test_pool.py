"""The one thread pool (somrl.runner.pool): results, order, errors, and Ctrl-C that cannot hang."""

import subprocess
import sys
import textwrap
import time

import pytest

from somrl.runner.pool import run_threads


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_results_come_back_in_the_order_of_the_calls_and_each_is_handed_over_once(threads):
    seen = []

    def fn(k, wait):
        time.sleep(wait)
        return k * k

    calls = [(k, 0.03 * ((7 * k) % 4)) for k in range(9)]
    assert run_threads(fn, calls, threads, on_done=lambda k, r: seen.append((k, r))) == [k * k for k in range(9)]
    assert sorted(seen) == [(k, k * k) for k in range(9)]


def test_an_error_stops_the_calls_not_started_and_is_raised():
    started = []

    def fn(k):
        started.append(k)
        time.sleep(0.05)
        if k == 1:
            raise ValueError("run 1 failed")
        return k

    with pytest.raises(ValueError, match="run 1 failed"):
        run_threads(fn, [(k,) for k in range(40)], 2)
    assert len(started) < 40


CHILD = textwrap.dedent("""
    import json, os, signal, threading, time, sys
    from somrl.runner.pool import run_threads

    presses = int(sys.argv[1])
    CALL = 1.2  # each call's seconds: long beside the presses (0.15 s apart), so a busy machine cannot finish one first
    done, started = [], []

    def fn(k):
        started.append(k)
        time.sleep(CALL)
        return k

    def press():
        for _ in range(presses):
            time.sleep(0.15)
            os.kill(os.getpid(), signal.SIGINT)

    threading.Thread(target=press, daemon=True).start()
    t0 = time.monotonic()
    try:
        run_threads(fn, [(k,) for k in range(20)], 2, on_done=lambda k, r: done.append(k))
        outcome = "finished"
    except KeyboardInterrupt:
        outcome = "interrupted"
    print(json.dumps({"outcome": outcome, "started": sorted(started), "done": sorted(done),
                      "seconds": time.monotonic() - t0,
                      "restored": signal.getsignal(signal.SIGINT) is signal.default_int_handler}))
""")


def _child(presses: int) -> dict:
    import json

    out = subprocess.run([sys.executable, "-c", CHILD, str(presses)], capture_output=True, text=True, timeout=60)
    return json.loads(out.stdout)


def test_ctrl_c_finishes_the_running_calls_keeps_them_and_starts_no_more():
    r = _child(1)
    assert r["outcome"] == "interrupted" and r["restored"]
    assert r["started"] == [0, 1] and r["done"] == [0, 1]  # the two running calls finished and were handed over
    assert r["seconds"] >= 1.2


def test_a_second_ctrl_c_does_not_wait_for_the_running_calls():
    r = _child(2)
    assert r["outcome"] == "interrupted" and r["restored"]
    assert r["started"] == [0, 1] and r["done"] == [] and r["seconds"] < 1.0


@pytest.mark.slow  # six interrupted reproduce runs and the resume
def test_repeated_ctrl_c_in_reproduce_always_exits_130_and_the_store_resumes(tmp_path):
    """Ctrl-C at six points of a grid's computation: each exits 130 within the timeout (a hang fails
    here), saying what the store kept, and the same command then finishes the grid."""
    import signal

    out = tmp_path / "g"
    argv = [sys.executable, "-m", "somrl", "reproduce", "--out", str(out), "--case", "1", "--units", "2-9",
            "--versions", "1-6", "--runs", "10", "--threads", "2"]
    interrupted = 0
    for delay in (0.2, 0.5, 0.8, 1.1, 1.4, 1.7):
        p = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        p.stderr.readline()  # the first progress line: the command is computing
        time.sleep(delay)
        p.send_signal(signal.SIGINT)
        _, err = p.communicate(timeout=120)
        assert p.returncode in (0, 130), err
        if p.returncode == 130:
            interrupted += 1
            assert f"cells are kept in {out}; the same command resumes with the others" in err
            assert "Traceback" not in err
    assert interrupted >= 3
    done = subprocess.run(argv, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and "48 cells computed" not in done.stdout
    assert len(list((out / "cells").glob("*.json"))) == 48
