#!/usr/bin/env bash
# Exports read back by the tools physicists use (Debian's python3 with python3-ase and python3-numpy,
# installed by scripts/setup):
#   1. run --trajectory t.xyz (and .xyz.gz): ase.io.read(index=":") gives one frame per sample, N rods
#      in order, Time = cycle · period, and positions whose centre of mass and dilatation equal the run's
#      own samples (series.csv) to 1e-12; get_velocities() gives the rods' velocities (the `velocities`
#      column, and with the heights the series' energy);
#   2. run --events e.npy: numpy loads it; its count is the JSON's collisions; its r is r_sequence.npy;
#      --events-max truncates and says so; --events-warmup adds the warm-up's collisions; in a dense column
#      with rests and merges, r_sequence.npy is the r of the records that are not a rest or a merge;
#   3. a single CRC rod: every plate record's rebound v' = V − r (v − V), flown freely under g, is the
#      next record's pre-impact speed; a completely inelastic rod (r = 0), which comes to rest at its
#      landings: the records flagged "ended in rest" (bit 1) are the JSON's resting_events, with r = 0;
#   4. SIGINT during a run with exports: exit 130, complete files of what was done, no temporary files;
#   5. render frames --mp4: says it wrote the video, ffprobe counts 30 frames of the right size; no
#      ffmpeg on PATH: exit 2;
#   6. bad input: exit 2, one line, nothing written.
# $1 = microbed binary, $2 = source dir.
set -euo pipefail
M=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
PY=/usr/bin/python3  # Debian's python: the one python3-ase and python3-numpy install into
$PY -c 'import ase, numpy' 2>/dev/null || fail "$PY cannot import ase and numpy (scripts/setup installs python3-ase python3-numpy)"
cd "$W"

# ---- 1 + 2: a short VDRC run with every export.
"$M" run --cycles 60 --warmup 300 --seed 3 --trajectory t.xyz --events e.npy --out o --json --quiet >run.json 2>/dev/null
"$M" run --cycles 60 --warmup 300 --seed 3 --trajectory tz.xyz.gz --trajectory-every 0.5 --json --quiet >runz.json 2>/dev/null
"$M" run --cycles 60 --warmup 300 --seed 3 --events w.npy --events-warmup --json --quiet >runw.json 2>/dev/null
"$M" run --cycles 60 --warmup 300 --seed 3 --events m.npy --events-max 100 --json --quiet >runm.json 2>runm.err
grep -q "100 records written, .* more dropped past --events-max 100" runm.err || fail "--events-max: $(cat runm.err)"
ls -a | grep -q '\.tmp\.' && fail "temporary files left: $(ls -a)"
$PY - <<'PY'
import csv, gzip, json, math
import numpy as np, ase.io
run = json.load(open("run.json")); p = run["params"]
N, period, spc = p["n"], p["period_s"], p["samples_per_cycle"]
frames = ase.io.read("t.xyz", index=":")
assert len(frames) == run["samples"] == run["trajectory_frames"], (len(frames), run["samples"])
series = list(csv.DictReader(open("o/series.csv")))
assert len(series) == len(frames)
d = p["d_m"]; a0g = p["a0_gamma_m"]; g = p["g"]
worst = 0.0
worst_e = 0.0
for f, row in zip(frames, series):
    # ASE's own velocities (momenta / masses, unit masses) are the rods' velocities: the `velocities`
    # column bit for bit (x / 1.0 is exact), and with the heights they give the series' energy.
    vel = f.get_velocities()
    assert vel.shape == (N, 3) and np.all(vel[:, :2] == 0), vel
    assert np.array_equal(vel[:, 2], f.arrays["velocities"][:, 2]), (vel[:, 2], f.arrays["velocities"][:, 2])
    assert np.all(f.get_masses() == 1.0)
    assert np.any(vel[:, 2] != 0), "all velocities zero"
    zz = f.get_positions()[:, 2]
    terms = np.concatenate([0.5 * vel[:, 2] ** 2, g * (zz - np.arange(N) * d - d / 2)])
    # 17 significant digits per value: each term is exact to ~1e-16 of itself, their sum to N·1e-16 of
    # Σ|terms|; 1e-12 of Σ|terms| is that with a wide margin.
    worst_e = max(worst_e, abs(terms.sum() - float(row["energy"])) / np.abs(terms).sum())
    z = f.get_positions()[:, 2]
    assert len(f) == N and all(np.diff(z) > 0), "rods not ordered"
    assert np.all(f.get_positions()[:, :2] == 0)
    assert f.get_chemical_symbols() == ["Fe"] * N
    assert list(f.arrays["id"]) == list(range(N))
    t, cyc = f.info["Time"], f.info["cycle"]
    assert abs(t - cyc * period) <= 1e-9 * t, (t, cyc)
    assert abs(cyc - float(row["t_cycles"])) <= 1e-12 * cyc
    zcm = z.mean() / d
    lam = ((z[-1] - (N - 1) * d - d / 2) - (z[0] - d / 2)) / a0g
    for mine, theirs in ((zcm, float(row["zcm_d"])), (lam, float(row["lambda"]))):
        worst = max(worst, abs(mine - theirs) / max(abs(theirs), 1e-300))
    assert f.cell[2][2] >= z.max() + d - 1e-15
assert worst <= 1e-12, worst
assert worst_e <= 1e-12, worst_e
# Every 0.5 cycles, gzip: frames on every 5th sample of the same run.
fz = ase.io.read(gzip.open("tz.xyz.gz", "rt"), index=":", format="extxyz")
assert len(fz) == math.ceil(len(frames) / (0.5 * spc)), (len(fz), len(frames))
for k, f in enumerate(fz):
    assert np.array_equal(f.get_positions(), frames[k * int(0.5 * spc)].get_positions())
side = json.load(open("t.json"))
assert side["params"]["seed"] == 3 and "--trajectory t.xyz" in side["command"] and "pos" in side["fields"]

e = np.load("e.npy")
assert e.dtype.names == ("t", "kind", "i", "v_below", "v_above", "r", "flags"), e.dtype
assert e.dtype.itemsize == 38
assert len(e) == run["collisions"] == run["events_written"] and run["events_dropped"] == 0
r_seq = np.load("o/r_sequence.npy")
assert np.array_equal(e["r"], r_seq), "event r differs from r_sequence.npy"
assert np.all(np.diff(e["t"]) >= 0) and set(np.unique(e["kind"])) <= {0, 1, 2}
assert np.all((e["i"] >= 0) & (e["i"] < N)) and np.all(e["i"][e["kind"] == 1] == 0)
assert np.all(e["i"][e["kind"] == 0] >= 1), "a rod-rod record's upper rod is at least rod 1"
pair = e[e["kind"] == 0]
assert np.all(pair["v_below"] > pair["v_above"]), "rod-rod records approach"
assert np.sum((e["flags"] & 1) > 0) == run["tc_elastic"]
assert json.load(open("e.json"))["records"] == len(e)
w = np.load("w.npy"); rw = json.load(open("runw.json"))
# The warm-up's collisions, those on the way to the next whole cycle (not counted in either), then the measurement's.
assert len(w) >= rw["collisions"] + rw["warmup_collisions"], (len(w), rw["collisions"], rw["warmup_collisions"])
assert len(w) < rw["collisions"] + rw["warmup_collisions"] + 1000, "more than the alignment to a whole cycle adds"
assert np.array_equal(w[-len(e):], e), "the measurement's records differ with --events-warmup"
m = np.load("m.npy"); rm = json.load(open("runm.json"))
assert len(m) == 100 and rm["events_written"] == 100 and rm["events_dropped"] == rm["collisions"] - 100
assert np.array_equal(m, e[:100])
print(f"1-2. {len(frames)} frames (worst deviation from the samples {worst:.1e}), {len(e)} events, "
      f"{len(w)} with the warm-up, 100 of {rm['collisions']} with --events-max 100")
PY

# ---- 2b: a dense column at g with rests and merges: r_sequence.npy holds the bounces only, i.e. the event
# log's r without the records of flags bit 1 (a landing into rest or a merge, r = 0 there).
dense=(--n 30 --gamma 1.5 --g-scale 1 --law crc --r 0.7 --contact merge --cycles 6 --warmup 100 --seed 3)
"$M" run "${dense[@]}" --events d.npy --out od --json --quiet >rund.json 2>/dev/null || fail "dense run with --events and --out"
$PY - <<'PY'
import json
import numpy as np
run = json.load(open("rund.json"))
e = np.load("d.npy"); r_seq = np.load("od/r_sequence.npy")
rest = (e["flags"] & 2) > 0
assert run["resting_events"] > 0 and run["merges"] > 0, ("no rests or merges: the case tests nothing", run["resting_events"], run["merges"])
assert len(e) == run["collisions"], (len(e), run["collisions"])
assert np.all(e["r"][rest] == 0), "a rest or merge record with r != 0"
assert np.array_equal(e["r"][~rest], r_seq), "the event log's r without rests and merges differs from r_sequence.npy"
assert len(r_seq) == len(e) - rest.sum() < len(e)
assert rest.sum() == run["resting_events"] + run["merges"], (rest.sum(), run["resting_events"], run["merges"])
side = json.load(open("od/r_sequence.json"))
assert side["length"] == len(r_seq) and "left out" in side["fields"]["r"], side["fields"]["r"]
print(f"2b. dense column: {len(e)} events, {rest.sum()} rests and merges (resting_events {run['resting_events']}, "
      f"merges {run['merges']}), r_sequence {len(r_seq)} = the other records' r")
PY

# ---- 3: one CRC rod on the plate: each rebound flies freely to the next impact.
"$M" run --n 1 --law crc --r 0.9 --gamma 3 --g-scale 1 --cycles 400 --warmup 50 --events one.npy --json --quiet >one.json 2>/dev/null
$PY - <<'PY'
import json
import numpy as np
run = json.load(open("one.json")); g = run["params"]["g"]
e = np.load("one.npy")
assert len(e) > 20 and np.all(e["kind"] == 1), "a single rod collides only with the plate"
worst, n = 0.0, 0
for a, b in zip(e[:-1], e[1:]):
    if a["flags"] or b["flags"]:
        continue  # a rest or a guard-made-elastic impact: not the free rebound of the law
    v_out = a["v_below"] - a["r"] * (a["v_above"] - a["v_below"])
    predicted = v_out - g * (b["t"] - a["t"])
    worst = max(worst, abs(predicted - b["v_above"]) / max(abs(b["v_above"]), 1e-3))
    n += 1
assert n >= 20, n
assert worst < 1e-9, worst
assert np.allclose(e["r"][e["flags"] == 0], 0.9)
print(f"3. single CRC rod: {n} free flights between plate impacts, worst relative mismatch {worst:.1e}")
PY
"$M" run --n 1 --law crc --r 0 --gamma 2 --g-scale 1 --cycles 50 --warmup 20 --events rest.npy --json --quiet >restrun.json 2>/dev/null
$PY - <<'PY'
import json
import numpy as np
run = json.load(open("restrun.json"))
e = np.load("rest.npy")
rested = (e["flags"] & 2) > 0
assert run["resting_events"] > 0, "a completely inelastic rod comes to rest on the plate"
assert np.sum(rested) == run["resting_events"], (np.sum(rested), run["resting_events"])
assert np.all(e["r"][rested] == 0) and np.all(e["kind"][rested] == 1)
print(f"3. completely inelastic rod: {np.sum(rested)} landings into rest, flagged, of {len(e)} records")
PY

# ---- 4: SIGINT mid-run with exports.
python3 -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])' \
  "$M" run --cycles 1000000 --warmup 300 --trajectory int.xyz --trajectory-every 1 --events iev.npy --quiet >/dev/null 2>int.err &
pid=$!
for _ in $(seq 1 200); do [ -n "$(ls -a | grep '^\.int\.xyz\.tmp')" ] && break; sleep 0.05; done
sleep 0.3
kill -INT $pid
rc=0
wait $pid || rc=$?
[ "$rc" -eq 130 ] || fail "SIGINT: exit $rc, expected 130 ($(cat int.err))"
ls -a | grep -q '\.tmp\.' && fail "SIGINT left temporary files: $(ls -a)"
$PY - <<'PY'
import ase.io, numpy as np, json
f = ase.io.read("int.xyz", index=":")
e = np.load("iev.npy")
assert len(f) > 0 and len(e) > 0, (len(f), len(e))
assert json.load(open("iev.json"))["records"] == len(e)
assert "pos" in json.load(open("int.json"))["fields"]
print(f"4. SIGINT: exit 130, {len(f)} complete frames and {len(e)} events kept")
PY

# ---- 5: movies.
"$M" render frames --frames 30 --every 0.1 --size 321x240 --out fr --mp4 m.mp4 >mp4.out 2>mp4.err || fail "render --mp4: $(cat mp4.err)"
grep -qF "wrote m.mp4 (30 frames, 321x240, 30 fps" mp4.out || fail "render --mp4 does not say it wrote the video: $(cat mp4.out)"
info=$(ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width,height,codec_name,pix_fmt -of csv=p=0 m.mp4)
[ "$info" = "h264,322,240,yuv420p,30" ] || fail "ffprobe: '$info' (expected h264, 322x240 padded to even, yuv420p, 30 frames)"
ls -a | grep -q '\.tmp\.' && fail "render --mp4 left temporary files"
rc=0
env PATH=/nonexistent "$M" render frames --frames 3 --out nof --mp4 n.mp4 >/dev/null 2>nof.err || rc=$?
[ "$rc" -eq 2 ] && [ "$(wc -l <nof.err)" -eq 1 ] && grep -q "ffmpeg is not on PATH" nof.err || fail "--mp4 without ffmpeg: exit $rc: $(cat nof.err)"
[ ! -e nof ] && [ ! -e n.mp4 ] || fail "--mp4 without ffmpeg wrote something"
echo "5. render --mp4: $info; without ffmpeg: exit 2"

# ---- 6: bad input.
bad() {  # bad EXPECTED ARGS...
  local want="$1" rc=0
  shift
  "$M" run --cycles 5 --warmup 10 --quiet "$@" >bad.out 2>bad.err || rc=$?
  [ "$rc" -eq 2 ] || fail "exit $rc (expected 2) for: $* ($(cat bad.err))"
  [ "$(wc -l <bad.err)" -eq 1 ] || fail "not one line for: $*: $(cat bad.err)"
  grep -qF -- "$want" bad.err || fail "for: $*: '$(cat bad.err)' lacks '$want'"
  [ ! -e b.xyz ] && [ ! -e b.npy ] && [ ! -e b.json ] || fail "bad input wrote a file: $*"
}
bad "--trajectory-every 0: must be a number of cycles > 0" --trajectory b.xyz --trajectory-every 0
bad "--trajectory-every -1" --trajectory b.xyz --trajectory-every -1
bad "--trajectory-every nan" --trajectory b.xyz --trajectory-every nan
bad "--trajectory-every 0.05: must be a whole number of sample intervals" --trajectory b.xyz --trajectory-every 0.05
bad "--trajectory-every needs --trajectory" --trajectory-every 1
bad "--trajectory 'b.txt': must end in .xyz" --trajectory b.txt
bad "--trajectory '/nonexistent/b.xyz'" --trajectory /nonexistent/b.xyz
bad "--events 'b.csv': must end in .npy" --events b.csv
bad "--events '/nonexistent/b.npy'" --events /nonexistent/b.npy
bad "--events-max -1: must be >= 0" --events b.npy --events-max -1
bad "--events-max and --events-warmup need --events" --events-warmup
bad "their descriptions would both be" --events b.npy --trajectory b.xyz
bad "--events 'b.csv': must end in .npy" --out newdir --events b.csv
[ ! -e newdir ] || fail "bad export input created the --out folder"
echo ok
