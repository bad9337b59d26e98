#!/usr/bin/env python3
"""Benchmarks of the Python module (not tests; numbers in docs/PERFORMANCE.md, "Python").

  PYTHONPATH=build/release/python /usr/bin/python3 tests/bench/python_bench.py build/release/microbed [K]

1. microbed.run(**case) against `microbed run --json --quiet` for the same case: wall and CPU time, the two
   alternated K times, minimum of each (the CLI's includes its process start, as a user sees it), and the
   JSON's own wall_s (the protocol alone, in both).
2. Session.advance in chunks of ~1 ms of engine time against one advance over the same span: collisions
   per CPU second (the engine's rate is the one-call rate), alternated K times, best of each. CPU time,
   because on a shared machine the wall clock also counts the time spent waiting for a core.
3. Ctrl-C latency: a child process in Session.advance(1e9) gets SIGINT; time until it has raised
   KeyboardInterrupt and printed so (K times, the worst).
"""
import json
import os
import resource
import signal
import subprocess
import sys
import time

import microbed

exe = sys.argv[1]
K = int(sys.argv[2]) if len(sys.argv) > 2 else 5
CASES = {
    "default": {},
    "default, long warm-up": {"warmup": 300000},
}


def cli_args(o):
    a = []
    for k, v in o.items():
        a += ["--" + k.replace("_", "-"), str(v)]
    return a


def child_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


print("1. microbed.run vs microbed run --json: s, min of", K, "alternated; 'inside' is the JSON's wall_s")
for name, case in CASES.items():
    m = {k: [] for k in ("cli", "cli_cpu", "cli_in", "py", "py_cpu", "py_in")}
    for _ in range(K):
        t, c = time.perf_counter(), child_cpu()
        out = subprocess.run([exe, "run", "--json", "--quiet"] + cli_args(case), capture_output=True, check=True)
        m["cli"].append(time.perf_counter() - t)
        m["cli_cpu"].append(child_cpu() - c)
        j = json.loads(out.stdout)
        m["cli_in"].append(j["wall_s"])
        t, c = time.perf_counter(), time.process_time()
        r = microbed.run(**case)
        m["py"].append(time.perf_counter() - t)
        m["py_cpu"].append(time.process_time() - c)
        m["py_in"].append(r["wall_s"])
    b = {k: min(v) for k, v in m.items()}
    same = j["lambda"] == r["lambda"] and j["collisions"] == r["collisions"]
    print(f"  {name}: {r['collisions']} collisions measured, results equal: {same}")
    print(f"    `microbed run --json`: wall {b['cli']:.4f}, CPU {b['cli_cpu']:.4f}, inside {b['cli_in']:.4f}")
    print(f"    microbed.run():        wall {b['py']:.4f}, CPU {b['py_cpu']:.4f}, inside {b['py_in']:.4f}")
    print(f"    ratios run()/CLI: wall {b['py'] / b['cli']:.3f}, CPU {b['py_cpu'] / b['cli_cpu']:.3f}, "
          f"inside {b['py_in'] / b['cli_in']:.3f}")

print("2. Session.advance in ~1-ms chunks vs one advance over the same span (collisions per CPU s; best of", K, ")")
for name, case in {"default (live)": {}, "paper-g (live)": {"preset": "paper-g"}}.items():
    probe = microbed.Session(live=True, **case)
    t = time.process_time()
    probe.advance(2000)
    cycles_per_ms = 2000 / ((time.process_time() - t) * 1e3)
    span = 1000 * cycles_per_ms  # ~1 s of work
    rates = {"one": [], "chunks": []}
    n = 1000
    for _ in range(K):
        for mode in ("one", "chunks"):
            s = microbed.Session(live=True, **case)
            calls = 1 if mode == "one" else n
            t = time.process_time()
            for i in range(1, calls + 1):
                s.advance_to(span * i / calls)
            rates[mode].append(s.snapshot()["collisions"] / (time.process_time() - t))
    one, ch = max(rates["one"]), max(rates["chunks"])
    print(f"  {name}: chunks of {span / n:.3g} cycles ({n} calls): {ch:.4g}/s; one call: {one:.4g}/s; "
          f"ratio {ch / one:.3f} (medians {sorted(rates['chunks'])[K // 2]:.4g} / {sorted(rates['one'])[K // 2]:.4g})")

print("3. Ctrl-C latency (s, worst of", K, ")")
child = ("import microbed, sys\ns = microbed.Session(live=True)\ns.advance(1)\nprint('ready', flush=True)\n"
         "try:\n    s.advance(1e9)\nexcept KeyboardInterrupt:\n    print('interrupted', flush=True)\n")
lat = []
for _ in range(K):
    p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, text=True)
    p.stdout.readline()
    time.sleep(0.5)
    t = time.perf_counter()
    p.send_signal(signal.SIGINT)
    line = p.stdout.readline()
    lat.append(time.perf_counter() - t)
    p.wait()
    assert line.strip() == "interrupted", line
print(f"  {max(lat):.4f} s (all: {', '.join(f'{x:.4f}' for x in lat)})")
