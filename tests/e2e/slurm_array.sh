#!/usr/bin/env bash
# `microbed sweep|map --slurm-submit --wait` on a private one-node Slurm cluster that this test starts
# (tests/e2e/lib/slurm_cluster.sh: munged, slurmctld, slurmd, every file in a temporary folder, every
# address 127.0.0.1, stopped by their pids at exit, failure included). Checks:
#   1. the merged table of a 4-task array equals the unsharded sweep's, row for row (timing columns aside),
#      and stdout is the one line "submitted array JOBID, merge JOBID";
#   2. after `scancel` of one array task mid-run, the merge job (and so --wait) exits 1 naming exactly
#      the points that task had not finished, and the task's finished points stay on disk;
#   3. `sbatch --array=K SCRIPT` (that task alone; it resumes) then `sbatch SCRIPT.merge` gives the table;
#   4. `map --quick --slurm-submit --wait` (3 tasks, merge = `map --from` the shards) writes the map.csv of
#      the unsharded map, row for row, and the same PNGs.
# Exit 77 (reported by ctest as skipped) only when the daemons cannot start here, saying why. The Slurm
# and munge packages not installed is a failure: scripts/setup installs them.
# $1 = microbed binary, $2 = source dir.
set -euo pipefail
M=$1
SRC=$2
fail() { echo "FAIL: $*" >&2; exit 1; }
for p in munged mungekey slurmctld slurmd sbatch scontrol squeue scancel sinfo python3; do
  command -v "$p" >/dev/null || fail "$p not installed (scripts/setup installs slurmctld slurmd slurm-client munge)"
done
# A test run inside a Slurm job must not hand that job's settings to this cluster's jobs.
while read -r v; do unset "$v"; done < <(compgen -e | grep '^SLURM_' || true)

W=$(mktemp -d)
chmod 755 "$W"
# shellcheck source=lib/slurm_cluster.sh
source "$SRC/tests/e2e/lib/slurm_cluster.sh"
cleanup() {
  local rc=$?
  slurm_cluster_stop
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then  # show what the cluster said
    tail -n 5 "$W"/cluster/slurmctld.log "$W"/cluster/slurmd.log "$W"/*/slurm/logs/* 2>/dev/null >&2 || true
  fi
  rm -rf "$W"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
if ! slurm_cluster_start "$W/cluster"; then
  echo "SKIP: a private Slurm cluster cannot start on this machine: $SLURM_CLUSTER_WHY"
  exit 77
fi

# 24 points, ~0.15 s of CPU each; 4 tasks of 6 points, one CPU each, 2 at a time on a 2-core node.
GRID=(--law vdrc,crc --g-scale 1,1e-4 --gamma log:3:30:3 --seed 1,2 --cycles 30000 --warmup 3000)
"$M" sweep "${GRID[@]}" --out "$W/all" -j 2 -q
echo "0. cluster up, unsharded sweep done (at ${SECONDS} s)"

same_table() {  # same_table A.csv B.csv: identical rows and columns (24 rows), timing columns aside
  python3 "$SRC/tests/e2e/lib/same_table.py" "$1" "$2" 24
}

rc=0
"$M" sweep "${GRID[@]}" -j 1 --slurm-tasks 4 --slurm-submit --wait --out "$W/ok" >"$W/ok.out" 2>"$W/ok.err" || rc=$?
[ "$rc" -eq 0 ] || { cat "$W/ok.err" >&2; fail "sweep --slurm-submit --wait exited $rc"; }
[ "$(wc -l <"$W/ok.out")" -eq 1 ] && grep -Eqx 'submitted array [0-9]+, merge [0-9]+' "$W/ok.out" ||
  { cat "$W/ok.out" >&2; fail "stdout is not the one line 'submitted array JOBID, merge JOBID'"; }
[ -f "$W/ok/slurm/sweep.sbatch" ] && [ -f "$W/ok/slurm/sweep.sbatch.merge" ] || fail "scripts not under --out/slurm/"
same_table "$W/all/results.csv" "$W/ok/results.csv" || fail "the Slurm table differs from the unsharded sweep"
echo "1. array of 4 + merge: 24 rows identical to the unsharded sweep (at ${SECONDS} s)"

# 2. Cancel task 4 once it has finished a point (5 of its 6 points are still to do then). scancel takes
# effect a moment later; should task 4 have finished all its points by then (a loaded machine), the
# cancellation did not happen mid-run: try again in a fresh folder (at most 3 times).
for try in 1 2 3; do
  C="$W/c$try"
  "$M" sweep "${GRID[@]}" -j 1 --slurm-tasks 4 --slurm-submit --wait --out "$C" >"$C.out" 2>"$C.err" &
  bg=$!
  for _ in $(seq 1 600); do grep -q submitted "$C.out" 2>/dev/null && break; sleep 0.1; done
  A=$(sed -n 's/^submitted array \([0-9]*\), merge \([0-9]*\)$/\1/p' "$C.out")
  [ -n "$A" ] || fail "no array job id in: $(cat "$C.out" "$C.err")"
  for _ in $(seq 1 2400); do
    [ -n "$(ls "$C/shard-4/points" 2>/dev/null)" ] && break
    sleep 0.05
  done
  [ -n "$(ls "$C/shard-4/points" 2>/dev/null)" ] || fail "task 4 finished no point within 120 s"
  scancel "${A}_4"
  rc=0
  wait "$bg" || rc=$?
  [ "$(ls "$C/shard-4/points" | wc -l)" -lt 6 ] && break
  echo "   (task 4 had finished all 6 points when the cancellation took effect; again)"
  [ "$try" -lt 3 ] || fail "task 4 finished before scancel took effect, 3 times"
done
[ "$rc" -eq 1 ] || { cat "$C.err" >&2; fail "--wait exited $rc after a cancelled task; expected the merge job's 1"; }
python3 - "$C" "$C.err" <<'PY'
import json, os, re, sys
d, err = sys.argv[1], open(sys.argv[2]).read()
mine = {p["index"] for p in json.load(open(f"{d}/shard-4/sweep.json"))["points"]}
done = {int(f[1:7]) for f in os.listdir(f"{d}/shard-4/points") if f.startswith("p")}
missing = sorted(mine - done)
assert mine == set(range(3, 24, 4)), mine
assert done and missing, (sorted(done), sorted(mine))
m = re.search(r"microbed merge: (\d+) of 24 points missing:([ \d]*)\n", err)
assert m, "the merge job's log does not name the missing points:\n" + err
named = [int(x) for x in m.group(2).split()]
assert named == missing, (named, missing)
assert "the missing points are in shard 4/4" in err, err
print(f"2. task 4 cancelled after {len(done)} of 6 points: merge exit 1 naming points {named}", end="")
PY
echo " (at ${SECONDS} s)"
[ ! -f "$C/results.csv" ] || fail "a failed merge wrote the table"

# 3. Resubmit task 4 alone (it resumes), then the merge step.
J=$(sbatch --parsable --array=4 "$C/slurm/sweep.sbatch")
st=$(slurm_wait_job "$J")
[ "$st" = "COMPLETED 0:0" ] || fail "resubmitted task 4: $st"
grep -q "points already finished" "$C"/slurm/logs/microbed-sweep-"${J}"_4.out ||
  fail "the resubmitted task did not resume: $(cat "$C"/slurm/logs/microbed-sweep-"${J}"_4.out)"
J2=$(sbatch --parsable "$C/slurm/sweep.sbatch.merge")
st=$(slurm_wait_job "$J2")
[ "$st" = "COMPLETED 0:0" ] || fail "merge after the resubmission: $st"
same_table "$W/all/results.csv" "$C/results.csv" || fail "the table after the resubmission differs"
echo "3. task 4 resubmitted (resumed), merge: 24 rows identical to the unsharded sweep (at ${SECONDS} s)"

# ---- map --quick through the array: the map folder (map.csv and its PNGs) equals the unsharded map's.
"$M" map --quick --out "$W/map-all" -j 2 -q
rc=0
"$M" map --quick -j 1 --slurm-tasks 3 --slurm-submit --wait --out "$W/map-ok" >"$W/map.out" 2>"$W/map.err" || rc=$?
[ "$rc" -eq 0 ] || { cat "$W/map.err" >&2; fail "map --slurm-submit --wait exited $rc"; }
grep -Eqx 'submitted array [0-9]+, merge [0-9]+' "$W/map.out" || fail "map: stdout is not the submitted line: $(cat "$W/map.out")"
[ -f "$W/map-ok/slurm/map.sbatch" ] && [ -f "$W/map-ok/slurm/map.sbatch.merge" ] || fail "map scripts not under --out/slurm/"
[ "$(ls -d "$W"/map-ok/shard-* | wc -l)" -eq 3 ] || fail "map: expected 3 shard folders: $(ls "$W/map-ok")"
python3 "$SRC/tests/e2e/lib/same_table.py" "$W/map-all/map.csv" "$W/map-ok/map.csv" 24 ||
  fail "the Slurm map.csv differs from the unsharded map's"
[ "$(cd "$W/map-all" && ls ./*.png)" = "$(cd "$W/map-ok" && ls ./*.png)" ] && [ -n "$(ls "$W"/map-ok/*.png)" ] ||
  fail "the Slurm map's PNGs differ from the unsharded map's: $(ls "$W/map-ok")"
echo -n "4. map --quick as an array of 3 + merge: 24 rows identical to the unsharded map, $(ls "$W"/map-ok/*.png | wc -l) PNGs"
echo " (at ${SECONDS} s)"
echo ok
