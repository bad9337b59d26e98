"""Ctrl-C: SIGINT from another process while the engine runs raises KeyboardInterrupt in the caller, the
run stopped part way; a map leaves its folder as `microbed map` does (resumable, no map.csv yet). The
latency is measured by tests/bench/python_bench.py, not here (no verdict depends on wall time)."""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

CHILD = textwrap.dedent("""
    import os, sys, time, microbed
    what = sys.argv[1]
    try:
        if what == "session":
            s = microbed.Session(live=True, n=10)
            s.advance(1)
            print("ready", flush=True)
            s.advance(1e9)
        elif what == "run":
            print("ready", flush=True)
            microbed.run(cycles=1e8, warmup=100)
        elif what == "map":
            print("ready", flush=True)
            microbed.map(quick=True, cycles=1e7, jobs=1, out=sys.argv[2])
        print("finished", flush=True)
    except KeyboardInterrupt:
        print("interrupted", s.t if what == "session" else "", flush=True)
""")

# Waiting for the child: a generous deadline that only turns a hang into a failure.
DEADLINE_S = 120


def interrupt(what, *args):
    env = dict(os.environ)
    p = subprocess.Popen([sys.executable, "-c", CHILD, what, *args], stdout=subprocess.PIPE, text=True, env=env)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.0)  # into the engine call (the check below proves it was in it)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=DEADLINE_S)
    assert p.returncode == 0, out
    return out.split()


def test_session_advance_is_interrupted():
    out = interrupt("session")
    assert out[0] == "interrupted"
    # It stopped inside advance(1e9): past where it was when it printed, far from the end.
    assert 1 < float(out[1]) < 1e9


def test_run_is_interrupted():
    assert interrupt("run") == ["interrupted"]


def test_map_is_interrupted_and_leaves_a_resumable_folder(tmp_path):
    d = tmp_path / "m"
    assert interrupt("map", str(d)) == ["interrupted"]
    assert (d / "map.json").exists() and not (d / "map.csv").exists()
