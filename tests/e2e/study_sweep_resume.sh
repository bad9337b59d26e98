#!/usr/bin/env bash
# Sweep resume after kill -9: finished points are kept (never recomputed), the rest are redone, and the
# final table equals that of an uninterrupted sweep (timing columns aside).
# $1 = microbed binary, $2 = source dir.
set -euo pipefail
M=$1
# shellcheck source=lib/kill_mid_run.sh
source "$2/tests/e2e/lib/kill_mid_run.sh"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
GRID=(--n 10 --g-scale 1e-4 --gamma 3,5,10,20 --seed 1,2,3 --cycles 40000 --warmup 3000)

# Reference: uninterrupted (two jobs).
"$M" sweep "${GRID[@]}" --out "$W/ref" -j 2 -q

# Interrupted: one job, killed with SIGKILL once at least two points are finished.
kill_mid_run "$W/cut" 2 "$M" sweep "${GRID[@]}" --out "$W/cut" -j 1 -q
before=$FINISHED
echo "killed with $before of 12 points finished"
if [ "$before" -ge 12 ]; then echo "FAIL: the sweep finished before the kill; make the points longer" >&2; exit 1; fi
[ ! -e "$W/cut/results.csv" ] || { echo "FAIL: results.csv written by a killed sweep" >&2; exit 1; }
# Every point file present is complete JSON (atomic writes).
for f in "$W"/cut/points/p*.json; do python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$f"; done
ls -l --time-style=+%s.%N "$W"/cut/points/p*.json | awk '{print $6, $7}' > "$W/mtimes_before"

# Resume.
"$M" sweep "${GRID[@]}" --out "$W/cut" -j 2 2> "$W/resume.log"
grep -q "$before of 12 points already finished" "$W/resume.log" || { cat "$W/resume.log" >&2; echo "FAIL: resume did not reuse the finished points" >&2; exit 1; }
grep -q "$((12 - before)) computed, $before reused" "$W/resume.log" || { cat "$W/resume.log" >&2; echo "FAIL: wrong computed/reused counts" >&2; exit 1; }
# The finished points were not rewritten.
ls -l --time-style=+%s.%N "$W"/cut/points/p*.json | awk '{print $6, $7}' | grep -F -f "$W/mtimes_before" | wc -l | grep -qx "$before" \
  || { echo "FAIL: finished point files were rewritten" >&2; exit 1; }

# Same table as the uninterrupted sweep, timing columns aside.
python3 - "$W/ref/results.csv" "$W/cut/results.csv" <<'PY'
import csv, sys
def load(p):
    rows = list(csv.DictReader(open(p)))
    for r in rows:
        for k in ("wall_s", "collisions_per_s"): r.pop(k, None)
    return rows
a, b = load(sys.argv[1]), load(sys.argv[2])
assert len(a) == 12, len(a)
assert a == b, "resumed table differs from the uninterrupted one"
print("resume ok: 12 rows identical")
PY
