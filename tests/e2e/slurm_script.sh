#!/usr/bin/env bash
# `microbed sweep --slurm-script FILE` without a cluster: the array script and FILE.merge it writes, run
# by hand as Slurm would run them (SLURM_ARRAY_TASK_ID=K for K = 1..M, then the merge step), give the
# unsharded sweep's table; the merge step without one shard fails naming its points and the shard; the
# #SBATCH lines follow --slurm-tasks, --jobs and --slurm-opt; every bad input exits 2 with one line and
# writes nothing. (tests/e2e/slurm_array.sh runs the same through a real Slurm.)
# $1 = microbed binary, $2 = source dir.
set -euo pipefail
M=$1
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
while read -r v; do unset "$v"; done < <(compgen -e | grep '^SLURM_' || true)
GRID=(--gamma 3,10,30 --seed 1,2 --cycles 200 --warmup 1000)  # 6 points

"$M" sweep "${GRID[@]}" --out "$W/all" -j 2 -q
"$M" sweep "${GRID[@]}" -j 1 --slurm-script "$W/job.sbatch" --slurm-tasks 3 --out "$W/s" \
  --slurm-opt time=00:10:00 --slurm-opt partition=short -q 2>"$W/gen.err"
grep -q "wrote $W/job.sbatch (array of 3 tasks, 1 CPU each, 6 points) and $W/job.sbatch.merge" "$W/gen.err" ||
  fail "generation message: $(cat "$W/gen.err")"
for l in '--array=1-3' '--cpus-per-task=1' '--time=00:10:00' '--partition=short' '--job-name=microbed-sweep' \
  "--output=$W/s/slurm/logs/%x-%A_%a.out" "--chdir=$PWD"; do
  grep -qxF -- "#SBATCH $l" "$W/job.sbatch" || fail "array script lacks '#SBATCH $l'"
done
for l in '--time=00:10:00' '--partition=short' '--job-name=microbed-sweep-merge'; do
  grep -qxF -- "#SBATCH $l" "$W/job.sbatch.merge" || fail "merge script lacks '#SBATCH $l'"
done
! grep -qE -- '^#SBATCH --(array|cpus-per-task)' "$W/job.sbatch.merge" || fail "the merge step is an array or takes the task's CPUs"
grep -qF -- "--shard=\"\$k/3\"" "$W/job.sbatch" || fail "tasks do not run shard k/3"
! grep -qE -- "--(slurm|csv|jsonl|out=$W/s )" "$W/job.sbatch" || fail "a task gets a Slurm, table or the top --out option"
[ -d "$W/s/slurm/logs" ] || fail "no log folder"

# Slurm's part, by hand: each task in turn, then the merge step.
for k in 1 2 3; do SLURM_ARRAY_TASK_ID=$k bash "$W/job.sbatch" 2>/dev/null; done
bash "$W/job.sbatch.merge" 2>"$W/merge.err" || fail "merge step: $(cat "$W/merge.err")"
python3 - "$W/all/results.csv" "$W/s/results.csv" "$W/all/results.jsonl" "$W/s/results.jsonl" <<'PY'
import csv, json, sys
T = ("wall_s", "collisions_per_s")
def strip(r):
    for k in T: r.pop(k, None)
    return r
a = [strip(r) for r in csv.DictReader(open(sys.argv[1]))]
b = [strip(r) for r in csv.DictReader(open(sys.argv[2]))]
assert len(a) == 6 and a == b, "the merge step's CSV differs from the unsharded sweep"
assert [strip(json.loads(l)) for l in open(sys.argv[3])] == [strip(json.loads(l)) for l in open(sys.argv[4])]
PY
# A task outside 1..M and a run outside Slurm are refused.
if SLURM_ARRAY_TASK_ID=4 bash "$W/job.sbatch" 2>/dev/null; then fail "task 4 of 3 ran"; fi
if bash "$W/job.sbatch" 2>/dev/null; then fail "the array script ran without SLURM_ARRAY_TASK_ID"; fi

# Shard 2 lost (never started): the merge step fails, naming points 1 and 4 and shard 2/3; no table.
rm -rf "$W/s/shard-2" "$W/s/results.csv" "$W/s/results.jsonl"
if bash "$W/job.sbatch.merge" 2>"$W/merge.err"; then fail "the merge step succeeded without shard 2"; fi
grep -q "array tasks that never started (no shard folder): 2" "$W/merge.err" || fail "absent task not named: $(cat "$W/merge.err")"
grep -q "microbed merge: 2 of 6 points missing: 1 4$" "$W/merge.err" || fail "missing points not named: $(cat "$W/merge.err")"
grep -q "the missing points are in shard 2/3" "$W/merge.err" || fail "shard not named: $(cat "$W/merge.err")"
[ ! -e "$W/s/results.csv" ] || fail "a failed merge step wrote the table"
# --allow-partial: the merge step writes what there is.
"$M" sweep "${GRID[@]}" -j 1 --slurm-script "$W/p.sbatch" --slurm-tasks 3 --out "$W/s" --allow-partial 2>/dev/null
bash "$W/p.sbatch.merge" 2>/dev/null || fail "merge step with --allow-partial failed"
[ "$(($(wc -l <"$W/s/results.csv") - 1))" -eq 4 ] || fail "partial table: $(wc -l <"$W/s/results.csv") lines"

# Defaults: M = min(points, 64), one CPU per task without --jobs, N with --jobs N; --slurm-submit's files.
"$M" sweep --gamma 1:70:70 --slurm-script "$W/d.sbatch" --out "$W/d" 2>/dev/null
grep -qxF '#SBATCH --array=1-64' "$W/d.sbatch" || fail "default M for 70 points is not 64"
grep -qxF '#SBATCH --cpus-per-task=1' "$W/d.sbatch" || fail "default CPUs per task is not 1"
"$M" sweep --gamma 1:5:5 -j 3 --slurm-script "$W/e.sbatch" --out "$W/e" 2>/dev/null
grep -qxF '#SBATCH --array=1-5' "$W/e.sbatch" && grep -qxF '#SBATCH --cpus-per-task=3' "$W/e.sbatch" ||
  fail "5 points with -j 3: not an array of 5 tasks of 3 CPUs"

# Bad input: exit 2, one line on stderr, nothing written.
bad() {  # bad EXPECTED_SUBSTRING ARGS...
  local want="$1" rc=0
  shift
  rm -rf "$W/b"
  "$@" >"$W/bad.out" 2>"$W/bad.err" || rc=$?
  [ "$rc" -eq 2 ] || fail "exit $rc (expected 2) for: $* ($(cat "$W/bad.err"))"
  [ "$(wc -l <"$W/bad.err")" -eq 1 ] || fail "not one line for: $*: $(cat "$W/bad.err")"
  grep -qF -- "$want" "$W/bad.err" || fail "for: $*: '$(cat "$W/bad.err")' lacks '$want'"
  [ ! -e "$W/b" ] || fail "bad input wrote $W/b: $*"
}
G=("$M" sweep "${GRID[@]}" --out "$W/b")
bad "--slurm-tasks 0: must be 1..6" "${G[@]}" --slurm-script "$W/x.sbatch" --slurm-tasks 0
bad "--slurm-tasks 7: must be 1..6" "${G[@]}" --slurm-script "$W/x.sbatch" --slurm-tasks 7
bad "--slurm-tasks" "${G[@]}" --slurm-script "$W/x.sbatch" --slurm-tasks abc
bad "--slurm-opt 'time': must be K=V" "${G[@]}" --slurm-script "$W/x.sbatch" --slurm-opt time
bad "--slurm-opt '=1'" "${G[@]}" --slurm-script "$W/x.sbatch" --slurm-opt =1
bad "the array is set by --slurm-tasks" "${G[@]}" --slurm-script "$W/x.sbatch" --slurm-opt array=1-3
bad "--slurm-script '$W/nodir/x.sbatch': folder '$W/nodir' does not exist" "${G[@]}" --slurm-script "$W/nodir/x.sbatch"
touch "$W/afile"
bad "--slurm-script '$W/afile/x.sbatch'" "${G[@]}" --slurm-script "$W/afile/x.sbatch"
bad "--slurm-script '$W': is a folder" "${G[@]}" --slurm-script "$W"
bad "--slurm-script needs --out DIR" "$M" sweep "${GRID[@]}" --slurm-script "$W/x.sbatch"
bad "sbatch not found on PATH" env PATH=/nonexistent "${G[@]}" --slurm-submit
bad "--wait needs --slurm-submit" "${G[@]}" --slurm-script "$W/x.sbatch" --wait
bad "--slurm-tasks needs --slurm-script FILE or --slurm-submit" "${G[@]}" --slurm-tasks 2
bad "--slurm-opt needs" "${G[@]}" --slurm-opt time=1:00:00
bad "--allow-partial needs" "${G[@]}" --allow-partial
bad "do not go with --slurm-script" "${G[@]}" --slurm-script "$W/x.sbatch" --shard 1/2
[ ! -e "$W/x.sbatch" ] && [ ! -e "$W/x.sbatch.merge" ] || fail "bad input wrote a script"
# ---- map: the same array, its merge step `map --from` the shard folders into the map folder.
MG=(--gammas 3,10 --g-scales 1e-4,1 --laws crc --seeds 1 --cycles 100 --warmup 500)  # 4 points
"$M" map "${MG[@]}" --out "$W/mall" -j 2 -q
"$M" map "${MG[@]}" -j 1 -q --slurm-script "$W/map.sbatch" --slurm-tasks 2 --out "$W/ms" 2>"$W/gen.err"
grep -q "wrote $W/map.sbatch (array of 2 tasks, 1 CPU each, 4 points)" "$W/gen.err" || fail "map generation: $(cat "$W/gen.err")"
grep -qxF -- '#SBATCH --job-name=microbed-map' "$W/map.sbatch" || fail "map array job name"
grep -qF -- "--gammas=3,10 --g-scales=1e-4,1 --laws=crc" "$W/map.sbatch" && grep -qF -- "--shard=\"\$k/2\"" "$W/map.sbatch" ||
  fail "map tasks do not run the map's shard k/2: $(tail -n 1 "$W/map.sbatch")"
grep -qF -- "map --from \"\${shards[@]}\" --out $W/ms" "$W/map.sbatch.merge" || fail "map merge step is not map --from"
SLURM_ARRAY_TASK_ID=1 bash "$W/map.sbatch" 2>/dev/null
if bash "$W/map.sbatch.merge" 2>"$W/merge.err"; then fail "the map merge step succeeded without task 2"; fi
grep -q "array tasks that never started (no shard folder): 2" "$W/merge.err" || fail "map: absent task not named: $(cat "$W/merge.err")"
grep -q "microbed map: 2 of 4 points missing: 1 3$" "$W/merge.err" || fail "map: missing points not named: $(cat "$W/merge.err")"
grep -q "the missing points are in shard 2/2" "$W/merge.err" || fail "map: shard not named: $(cat "$W/merge.err")"
[ ! -e "$W/ms/map.csv" ] || fail "a failed map merge step wrote map.csv"
SLURM_ARRAY_TASK_ID=2 bash "$W/map.sbatch" 2>/dev/null
bash "$W/map.sbatch.merge" 2>"$W/merge.err" || fail "map merge step: $(cat "$W/merge.err")"
python3 "$(dirname "$0")/lib/same_table.py" "$W/mall/map.csv" "$W/ms/map.csv" 4 ||
  fail "the map merge step's map.csv differs from the unsharded map"
ls "$W"/ms/*.png >/dev/null 2>&1 || fail "the map merge step wrote no PNG"
MGB=("$M" map "${MG[@]}" --out "$W/b")
bad "--shard does not go with --slurm-script" "${MGB[@]}" --slurm-script "$W/x.sbatch" --shard 1/2
bad "--slurm-tasks 5: must be 1..4" "${MGB[@]}" --slurm-script "$W/x.sbatch" --slurm-tasks 5
bad "--allow-partial goes with --from or with --slurm-script" "${MGB[@]}" --allow-partial
bad "--from does not go with --slurm-script" "$M" map --from "$W/mall" --out "$W/b" --slurm-script "$W/x.sbatch"
[ ! -e "$W/x.sbatch" ] || fail "bad map input wrote a script"
echo ok
