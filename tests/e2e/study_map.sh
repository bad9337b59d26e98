#!/usr/bin/env bash
# `microbed map`: --quick writes map.csv with every column, every PNG and the manifest; its values at Γ = 10
# are those of plain `run`s of the same points (seed means and standard errors) and agree with paper-protocol
# runs within their errors; two shards merged (`merge`, `map --from`) equal the unsharded map row for row; a
# map killed with SIGKILL mid-run and restarted gives the same CSV; bad input exits 2 with one line and
# leaves nothing behind.
# $1 = microbed binary, $2 = source dir.
set -euo pipefail
M=$1
# shellcheck source=lib/kill_mid_run.sh
source "$2/tests/e2e/lib/kill_mid_run.sh"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT

# ---- map --quick (no wall-time verdict here: the < 60 s target is measured in docs/STUDY.md).
start=$(date +%s)
"$M" map --quick --out "$W/q" -j 2 -q
echo "map --quick took $(( $(date +%s) - start )) s"
for f in map.csv map.json manifest.json lambda_crc.png lambda_vdrc.png zbar_crc.png zbar_vdrc.png \
         tau_d_f_crc.png tau_d_f_vdrc.png ratio.png regime.png; do
  [ -s "$W/q/$f" ] || { echo "FAIL: map --quick did not write $f" >&2; ls "$W/q" >&2; exit 1; }
done
# A rerun reuses every point and writes the same table.
cp "$W/q/map.csv" "$W/q1.csv"
"$M" map --quick --out "$W/q" -j 2 2> "$W/rerun.log"
grep -q "0 computed, 48 reused" "$W/rerun.log" || { cat "$W/rerun.log" >&2; echo "FAIL: rerun recomputed points" >&2; exit 1; }
cmp "$W/q1.csv" "$W/q/map.csv" || { echo "FAIL: rerun changed map.csv" >&2; exit 1; }

# Plain runs of the Γ = 10 points with the map's statistics (seeds 1, 2), and with the paper's protocol (seed 1).
for law in vdrc crc; do
  for g in 1e-4 1; do
    for s in 1 2; do
      "$M" run --law "$law" --gamma 10 --g-scale "$g" --cycles 500 --warmup 3000 --seed "$s" --json > "$W/run_${law}_${g}_$s.json"
    done
    "$M" run --law "$law" --gamma 10 --g-scale "$g" --seed 1 --json > "$W/paper_${law}_${g}.json"
  done
done
python3 - "$W" <<'PY'
import csv, json, math, os, statistics, sys
w = sys.argv[1]
cols = ["law", "n", "gamma", "g_scale", "lambda", "lambda_err", "zbar", "zbar_err", "tau_d_f", "tau_d_f_err",
        "tc_elastic_fraction", "contact_time_fraction", "guard_dissipation_fraction", "regime", "seeds"]
rows = list(csv.reader(open(os.path.join(w, "q", "map.csv"))))
assert rows[0] == cols, rows[0]
rows = [dict(zip(cols, r)) for r in rows[1:]]
assert len(rows) == 2 * 4 * 3, len(rows)   # laws x Γ x g
assert {r["law"] for r in rows} == {"crc", "vdrc"}
assert {float(r["gamma"]) for r in rows} >= {10.0} and len({r["gamma"] for r in rows}) >= 4
assert {float(r["g_scale"]) for r in rows} >= {1.0, 1e-4}
for r in rows:
    assert r["regime"] in ("fluidised", "condensed", "locked", "guard-set"), r
    assert r["seeds"] == "2", r
    for k in ("lambda", "lambda_err", "zbar", "zbar_err", "tau_d_f", "tau_d_f_err", "tc_elastic_fraction",
              "contact_time_fraction"):
        assert math.isfinite(float(r[k])), (k, r)
    # Read from the runs when the engine reports it; empty (not a made-up number) when it does not.
    g = r["guard_dissipation_fraction"]
    assert g == "" or 0 <= float(g) <= 1, r
man = json.load(open(os.path.join(w, "q", "manifest.json")))
assert man["grid"]["laws"] == ["crc", "vdrc"] and man["quick"] is True
assert "map --quick" in man["command"], man["command"]
assert man["pngs_written"] is True, man
assert sum(man["regime_counts"].values()) == len(rows)

def res(p):
    return json.load(open(p))
checked = 0
for law in ("vdrc", "crc"):
    for g in ("1e-4", "1"):
        row = [r for r in rows if r["law"] == law and float(r["gamma"]) == 10 and float(r["g_scale"]) == float(g)]
        assert len(row) == 1, (law, g)
        row = row[0]
        runs = [res(os.path.join(w, f"run_{law}_{g}_{s}.json")) for s in (1, 2)]
        for k in ("lambda", "zbar", "tau_d_f"):
            v = [x[k] for x in runs]
            mean, err = statistics.mean(v), statistics.stdev(v) / math.sqrt(2)
            # The same runs: the map's value is their mean and its error their standard error (to round-off).
            assert math.isclose(float(row[k]), mean, rel_tol=1e-12), (law, g, k, row[k], mean)
            assert math.isclose(float(row[k + "_err"]), err, rel_tol=1e-9, abs_tol=1e-15), (law, g, k, row[k + "_err"], err)
        # Against the paper's protocol (5000 cycles, 30000 collisions per rod warm-up, seed 1): both are
        # estimates of the same λ, so they differ by less than 4 combined standard errors (a 4-sigma band:
        # a false alarm about 1 in 16000). Each error is the runs' own batch-means error (two seeds with
        # one degree of freedom give too noisy a scatter to build a band on), times its reported
        # error_correlation_factor (how much the batch means underestimate it, 1 when they do not).
        p = res(os.path.join(w, f"paper_{law}_{g}.json"))
        e_map = math.sqrt(sum((x["lambda_err"] * max(1, x["error_correlation_factor"])) ** 2 for x in runs)) / 2
        e_run = p["lambda_err"] * max(1, p["error_correlation_factor"])
        diff = abs(float(row["lambda"]) - p["lambda"])
        print(f"{law} g={g}: map λ = {float(row['lambda']):.3f} ± {e_map:.3f}, paper-protocol run λ = "
              f"{p['lambda']:.3f} ± {e_run:.3f}")
        assert diff < 4 * math.hypot(e_map, e_run), (law, g, row["lambda"], p["lambda"], e_map, e_run)
        checked += 1
assert checked == 4
print("map --quick ok:", len(rows), "rows")
PY

# ---- Shards: two shards (in parallel, one job each) merged with `merge` and with `map --from`.
"$M" map --quick --shard 1/2 --out "$W/s1" -j 1 -q &
p1=$!
"$M" map --quick --shard 2/2 --out "$W/s2" -j 1 -q
wait "$p1"
[ ! -e "$W/s1/map.csv" ] || { echo "FAIL: a shard folder has a map.csv of its partial points" >&2; exit 1; }
"$M" merge "$W/s2" "$W/s1" --out "$W/merged.csv"
cmp "$W/q/map.csv" "$W/merged.csv" || { diff "$W/q/map.csv" "$W/merged.csv" | head >&2; echo "FAIL: merged shards differ from the unsharded map" >&2; exit 1; }
"$M" map --from "$W/s1" "$W/s2" --out "$W/from" -q
cmp "$W/q/map.csv" "$W/from/map.csv" || { echo "FAIL: map --from differs from the unsharded map" >&2; exit 1; }
for f in ratio.png regime.png lambda_vdrc.png manifest.json; do [ -s "$W/from/$f" ] || { echo "FAIL: map --from did not write $f" >&2; exit 1; }; done
# One shard alone is incomplete: both report the missing points and fail.
if "$M" merge "$W/s1" --out "$W/partial.csv" 2> "$W/err"; then echo "FAIL: merge of 1 of 2 shards succeeded" >&2; exit 1; fi
grep -q "24 of 48 points missing" "$W/err" || { cat "$W/err" >&2; echo "FAIL: missing points not reported" >&2; exit 1; }
[ ! -e "$W/partial.csv" ] || { echo "FAIL: a failed merge wrote its table" >&2; exit 1; }
if "$M" map --from "$W/s1" --out "$W/from1" -q 2>/dev/null; then echo "FAIL: map --from one shard succeeded" >&2; exit 1; fi
[ ! -e "$W/from1" ] || { echo "FAIL: a failed map --from left a folder" >&2; exit 1; }
echo "shards ok"

# ---- SIGKILL mid-run, then restart: the same CSV as an uninterrupted map.
G=(--laws vdrc,crc --gammas 3,10 --g-scales 1e-4,1e-2 --seeds 2 --cycles 20000 --warmup 3000)
"$M" map "${G[@]}" --out "$W/ref" -j 2 -q
kill_mid_run "$W/cut" 2 "$M" map "${G[@]}" --out "$W/cut" -j 1 -q
before=$FINISHED
echo "killed with $before of 16 points finished"
[ "$before" -lt 16 ] || { echo "FAIL: the map finished before the kill; make the points longer" >&2; exit 1; }
[ ! -e "$W/cut/map.csv" ] || { echo "FAIL: map.csv written by a killed map" >&2; exit 1; }
"$M" map "${G[@]}" --out "$W/cut" -j 2 2> "$W/resume.log"
grep -q "$((16 - before)) computed, $before reused" "$W/resume.log" || { cat "$W/resume.log" >&2; echo "FAIL: resume did not reuse the finished points" >&2; exit 1; }
cmp "$W/ref/map.csv" "$W/cut/map.csv" || { echo "FAIL: the restarted map's CSV differs" >&2; exit 1; }
echo "kill + restart ok"

# ---- Bad input: exit 2, one line naming the problem, nothing written.
bad() {
  local want=$1; shift
  local out="$W/bad"
  rm -rf "$out"
  set +e
  "$M" map "$@" --out "$out" > "$W/bad.out" 2> "$W/bad.err"
  local rc=$?
  set -e
  [ "$rc" -eq 2 ] || { echo "FAIL: map $* exited $rc, not 2" >&2; cat "$W/bad.err" >&2; exit 1; }
  [ "$(wc -l < "$W/bad.err")" -eq 1 ] || { echo "FAIL: map $*: not one line" >&2; cat "$W/bad.err" >&2; exit 1; }
  grep -qF -- "$want" "$W/bad.err" || { echo "FAIL: map $*: message does not name '$want'" >&2; cat "$W/bad.err" >&2; exit 1; }
  [ ! -e "$out" ] || { echo "FAIL: map $* left $out behind" >&2; exit 1; }
}
bad "--gammas ''" --gammas ''
bad "--gammas '3,2,3': 3 is given twice" --gammas 3,2,3
bad "0.01 is given twice" --g-scales 1e-2,1e-2
bad "'VDRCC' is not a law of the map; allowed: crc, vdrc, bizon, mcnamara-falcon, table (did you mean vdrc?)" --laws crc,VDRCC
bad "every Γ must be > 0" --gammas 0,5
bad "every Γ must be > 0" --gammas=-1
bad "(0, 1e3]" --g-scales 0
bad "(0, 1e3]" --g-scales 2000
bad "'foo' is not a law" --laws crc,foo
bad "--seeds" --seeds 0
bad "--shard '3/2'" --shard 3/2
bad "use --gammas" --gamma 5
bad "use --laws" --law crc
bad "every N must be an integer" --ns 2.5
echo ok
