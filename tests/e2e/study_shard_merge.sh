#!/usr/bin/env bash
# Shards run with GNU parallel, then `microbed merge`, give exactly the table of the unsharded sweep
# (timing columns aside); a missing shard is reported and fails the merge.
# $1 = microbed binary, $2 = source dir.
set -euo pipefail
M=$1
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
GRID=(--law vdrc,crc --g-scale 1,1e-4 --gamma log:3:30:3 --seed 1,2 --cycles 300 --warmup 2000)

"$M" sweep "${GRID[@]}" --out "$W/all" -j 2 -q
command -v parallel >/dev/null || { echo "FAIL: GNU parallel not installed (scripts/setup installs it)" >&2; exit 1; }
# Three shards, two at a time, one job each: what a cluster does with one node per shard.
parallel --halt now,fail=1 -j 2 "$M" sweep "${GRID[@]}" --shard {}/3 --out "$W/shard{}" -j 1 -q ::: 1 2 3
"$M" merge "$W"/shard1 "$W"/shard2 "$W"/shard3 --out "$W/merged.csv"
"$M" merge "$W"/shard3 "$W"/shard1 "$W"/shard2 --out "$W/merged.jsonl"

python3 - "$W/all/results.csv" "$W/merged.csv" "$W/all/results.jsonl" "$W/merged.jsonl" <<'PY'
import csv, json, sys
T = ("wall_s", "collisions_per_s")
def load(p):
    rows = list(csv.DictReader(open(p)))
    for r in rows:
        for k in T: r.pop(k, None)
    return rows
a, b = load(sys.argv[1]), load(sys.argv[2])
assert len(a) == 24, len(a)
assert list(csv.reader(open(sys.argv[1])))[0] == list(csv.reader(open(sys.argv[2])))[0], "headers differ"
assert a == b, "merged CSV differs from the unsharded sweep"
def loadj(p):
    out = []
    for line in open(p):
        r = json.loads(line)
        for k in T: r.pop(k, None)
        out.append(r)
    return out
assert loadj(sys.argv[3]) == loadj(sys.argv[4]), "merged JSONL differs"
print("shard+merge ok: 24 rows identical")
PY

# A missing shard: merge reports the missing points and fails; --allow-partial writes what there is.
if "$M" merge "$W"/shard1 "$W"/shard2 --out "$W/partial.csv" 2> "$W/err"; then
  echo "FAIL: merge of 2 of 3 shards succeeded" >&2; exit 1
fi
grep -q "8 of 24 points missing" "$W/err" || { cat "$W/err" >&2; echo "FAIL: missing points not reported" >&2; exit 1; }
"$M" merge "$W"/shard1 "$W"/shard2 --out "$W/partial.csv" --allow-partial 2>/dev/null
[ "$(($(wc -l < "$W/partial.csv") - 1))" -eq 16 ] || { echo "FAIL: partial table has the wrong size" >&2; exit 1; }
# Folders of different sweeps are refused.
"$M" sweep --gamma 5 --cycles 50 --warmup 100 --out "$W/other" -q
if "$M" merge "$W"/shard1 "$W"/other --out "$W/bad.csv" 2>/dev/null; then echo "FAIL: merged different sweeps" >&2; exit 1; fi
echo ok
