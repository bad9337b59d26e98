#!/usr/bin/env bash
# Does sharding over a Slurm array cost anything on one node? The same sweep, back to back in one run:
#   plain     microbed sweep GRID -j C                   (one process, C threads)
#   array-C   --slurm-tasks C -j 1 --slurm-script S      (C tasks of one CPU each, all at once)
#   array-4C  --slurm-tasks 4C -j 1 --slurm-script S     (4C tasks, C at a time)
# on a private one-node cluster (tests/e2e/lib/slurm_cluster.sh), C = nproc. The arrays are submitted as
# --slurm-submit does (the array, then the merge with --dependency=afterany) and waited for every 0.5 s.
# For each run: wall time (for the arrays: from submission to the end of the merge job), its ratio to the
# plain run of the same round, and the CPU time (user + sys) of the microbed processes that computed
# (bash's `time` around each task). On a machine shared with other work the wall times mostly measure
# the scheduler: with autogroups (/proc/sys/kernel/sched_autogroup_enabled) each Slurm task, in its own
# session, gets a CPU share of its own, where the plain run's threads share one. The CPU times compare
# the work itself. A benchmark, never run as a test. With COMMAND = map: `map --quick --cycles CYCLES` (48 points; CYCLES
# its run length) instead of the sweep, its map.csv compared.
# usage: tests/bench/slurm_shards.sh MICROBED [ROUNDS] [CYCLES] [sweep|map]
set -euo pipefail
M=$(readlink -f "$1")
ROUNDS=${2:-2}
CYCLES=${3:-200000}
CMD=${4:-sweep}
SRC=$(cd "$(dirname "$0")/../.." && pwd)
while read -r v; do unset "$v"; done < <(compgen -e | grep '^SLURM_' || true)
W=$(mktemp -d)
chmod 755 "$W"
source "$SRC/tests/e2e/lib/slurm_cluster.sh"
trap 'slurm_cluster_stop; rm -rf "$W"' EXIT
trap 'exit 130' INT TERM
slurm_cluster_start "$W/cluster" || { echo "cannot start a private Slurm: $SLURM_CLUSTER_WHY" >&2; exit 1; }
C=$(nproc)
GRID=(--law vdrc,crc --g-scale 1,1e-4 --gamma log:3:30:3 --seed 1:4:4 --cycles "$CYCLES" --warmup 3000 -q)
TABLE=results.csv
[ "$CMD" = map ] && { GRID=(--quick --cycles "$CYCLES" -q); TABLE=map.csv; }
now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.3f\", $1 }"; }
cpu_of() { awk '/^cpu / { s += $2 + $3 } END { printf "%.1f", s }' "$@"; }  # sum of "cpu USER SYS" lines
echo "$CMD: ${GRID[*]} (48 points), $C CPUs, $("$M" --version), load average $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-6s %-9s %8s %8s %8s %9s\n' round run wall_s ratio cpu_s cpu_ratio
for r in $(seq 1 "$ROUNDS"); do
  t0=$(now)
  { TIMEFORMAT='cpu %U %S'; time "$M" "$CMD" "${GRID[@]}" -j "$C" --out "$W/r$r-plain"; } 2>"$W/r$r-plain.time"
  t1=$(now)
  base=$(calc "$t1 - $t0") base_cpu=$(cpu_of "$W/r$r-plain.time")
  printf '%-6s %-9s %8.1f %8.3f %8.1f %9.3f\n' "$r" plain "$base" 1 "$base_cpu" 1
  for m in "$C" $((4 * C)); do
    d="$W/r$r-a$m" s="$W/r$r-a$m.sbatch"
    "$M" "$CMD" "${GRID[@]}" -j 1 --slurm-tasks "$m" --slurm-script "$s" --out "$d" 2>/dev/null
    # Each task times its microbed process: "cpu USER SYS" on its log.
    sed -i "s/^exec /TIMEFORMAT='cpu %U %S'; time /" "$s"
    t0=$(now)
    a=$(sbatch --parsable "$s")
    j=$(sbatch --parsable --dependency=afterany:"$a" "$s.merge")
    st=$(slurm_wait_job "$j" 3600)
    t1=$(now)
    [ "$st" = "COMPLETED 0:0" ] || { echo "merge job $j: $st" >&2; exit 1; }
    w=$(calc "$t1 - $t0") cpu=$(cpu_of "$d"/slurm/logs/microbed-"$CMD"-"$a"_*.out)
    printf '%-6s %-9s %8.1f %8.3f %8.1f %9.3f\n' "$r" "array-$m" "$w" "$(calc "$w / $base")" "$cpu" \
      "$(calc "$cpu / $base_cpu")"
    python3 - "$W/r$r-plain/$TABLE" "$d/$TABLE" <<'PY'
import csv, sys
T = ("wall_s", "collisions_per_s")
a, b = ([{k: v for k, v in r.items() if k not in T} for r in csv.DictReader(open(p))] for p in sys.argv[1:])
assert len(a) in (24, 48) and a == b, "the array's table differs from the plain run's"
PY
  done
done
echo "load average at the end $(cut -d' ' -f1-3 /proc/loadavg)"
