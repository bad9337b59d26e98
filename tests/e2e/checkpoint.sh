#!/usr/bin/env bash
# run --save-state / --checkpoint-every / --resume (docs/EXPORTS.md, "Checkpoints"):
#   1. a run interrupted by SIGINT during the warm-up, mid-measurement, or right after a checkpoint that
#      sits exactly on a sample time, then resumed, gives the uninterrupted run bit for bit: run --json
#      minus its timing keys, and --out's pdf_r.csv, pdf_v.csv, series.csv, r_sequence.npy byte for byte;
#      for VDRC, random (with an --r-pdf file) and a dense column at g with merges and rests (checked > 0);
#   2. a run of T1 cycles resumed with --cycles T2 is the run of T1 + T2 cycles;
#   3. SIGINT leaves the last complete checkpoint and no temporary file; exit 130; a Ctrl-C from outside,
#      wherever it lands, resumes to the whole run as well;
#   4. bad input: exit 2, one line on stderr naming the problem, nothing on stdout, nothing written.
# The SIGINT comes from the run itself (MICROBED_TEST_SIGINT_AFTER_CHECKPOINT=K: right after the K-th
# checkpoint), so the split points are known. Usage: checkpoint.sh MICROBED SOURCE_DIR
set -u
bin=$(realpath "$1")
src_dir=$(realpath "$2")
. "$src_dir/tests/e2e/lib/readonly.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cd "$tmp" || exit 1
py=/usr/bin/python3; [ -x "$py" ] || py=python3
fail=0
skipped=""     # checks that cannot run here: reported with SKIP, and the script exits 77 unless something failed
runner=command # bad() runs the binary through this (readonly_run for the read-only folder)
say() { echo "FAIL: $*"; fail=1; }

# same A.json B.json: the two run --json objects are equal without their timing keys.
same_json() {
  "$py" - "$1" "$2" <<'PY'
import json, sys
def load(f):
    j = json.load(open(f))
    for k in ("wall_s", "collisions_per_s"):
        j.pop(k, None)
    return j
a, b = load(sys.argv[1]), load(sys.argv[2])
if a != b:
    diff = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    print("differ in", diff[:8]); sys.exit(1)
PY
}
# same_out DIR_A DIR_B: --out folders equal (the data files byte for byte, summary.json without timing).
same_out() {
  local f
  for f in pdf_r.csv pdf_v.csv series.csv r_sequence.npy; do
    cmp -s "$1/$f" "$2/$f" || { say "$2/$f differs from $1/$f"; return; }
  done
  same_json "$1/summary.json" "$2/summary.json" || say "$2/summary.json differs from $1/summary.json"
}
# interrupted NAME K ARGS...: the run ARGS with checkpoints, stopped by SIGINT after its K-th checkpoint;
# expects exit 130 and one stderr line saying where the checkpoint stands (printed as NAME.where).
interrupted() {
  local name="$1" k="$2"; shift 2
  MICROBED_TEST_SIGINT_AFTER_CHECKPOINT="$k" "$bin" run --quiet --json "$@" --save-state "$name.ckpt" \
    >"$name.int.json" 2>"$name.int.err"
  local rc=$?
  [ "$rc" -eq 130 ] || say "$name: interrupted run exited $rc, expected 130 ($(cat "$name.int.err"))"
  [ -s "$name.int.json" ] && say "$name: an interrupted run printed a result"
  grep -q "holds the last checkpoint" "$name.int.err" || say "$name: stderr: $(cat "$name.int.err")"
  ls -a | grep -q '\.tmp\.' && say "$name: temporary files left: $(ls -a | grep '\.tmp\.')"
  sed -n 's/.*last checkpoint (\(.*\))$/\1/p' "$name.int.err" >"$name.where"
}
# resumed NAME REF [ARGS...]: resume NAME.ckpt with --out and compare with the reference run REF.
resumed() {
  local name="$1" ref="$2"; shift 2
  "$bin" run --quiet --json --resume "$name.ckpt" --out "$name.out" "$@" >"$name.json" 2>"$name.err" ||
    { say "$name: resume failed: $(cat "$name.err")"; return; }
  same_json "$ref.json" "$name.json" || say "$name: resumed run --json differs from $ref"
  same_out "$ref.out" "$name.out"
}

# ---- 1. splits of three columns -----------------------------------------------------------------------
printf 'r_lo,r_hi,density\n0.5,0.8,1\n0.8,1.0,4\n' >pdf.csv
vdrc=(--cycles 150 --warmup 300 --seed 5)
random=(--law random --r-pdf pdf.csv --cycles 150 --warmup 300 --seed 9)
dense=(--n 30 --gamma 1.5 --g-scale 1 --law crc --r 0.7 --contact merge --cycles 6 --warmup 100 --seed 3)
for case in vdrc random dense; do
  eval "args=(\"\${${case}[@]}\")"
  "$bin" run --quiet --json "${args[@]}" --out "$case.whole.out" >"$case.whole.json" 2>/dev/null ||
    say "$case: whole run failed"
done
"$py" - dense.whole.json <<'PY' || say "dense: the column did not merge and rest (the case would not test clusters and the stack)"
import json, sys
j = json.load(open(sys.argv[1]))
print(f"dense column: {j['merges']} merges, {j['resting_events']} rests, {j['stack_collisions']} bounces on the stack")
sys.exit(0 if j["merges"] > 0 and j["resting_events"] > 0 and j["stack_collisions"] > 0 else 1)
PY
# (case, every, K): the 3rd checkpoint of a 5-cycle (0.05 for the dense column) interval is in the warm-up
# (about 45 chunks of 1/50 of it, each long enough for a checkpoint), the K-th below in the measurement.
for spec in "vdrc 5 3" "vdrc 5 60" "random 5 3" "random 5 45" "dense 0.05 3" "dense 0.05 45"; do
  read -r case every k <<<"$spec"
  eval "args=(\"\${${case}[@]}\")"
  name="$case.k$k"
  was=$fail; fail=0
  interrupted "$name" "$k" "${args[@]}" --out "$name.int.out" --checkpoint-every "$every"
  resumed "$name" "$case.whole"
  [ "$fail" -eq 0 ] && echo "$name: split at ($(cat "$name.where")): resumed = whole"
  fail=$((fail | was))
done
grep -q '^warm-up' vdrc.k3.where || say "vdrc.k3: not split in the warm-up ($(cat vdrc.k3.where))"
grep -q '^warm-up' dense.k3.where || say "dense.k3: not split in the warm-up ($(cat dense.k3.where))"
for name in vdrc.k60 random.k45 dense.k45; do
  grep -q '^measurement' $name.where || say "$name: not split in the measurement ($(cat $name.where))"
done
# On a whole cycle of the sample grid: with checkpoints every cycle, each one of the measurement is taken
# just after the sample at a whole cycle t0 + m (10 samples per cycle: 10 m + 1 taken).
was=$fail; fail=0
interrupted vdrc.grid 58 "${vdrc[@]}" --out vdrc.grid.int.out --checkpoint-every 1
resumed vdrc.grid vdrc.whole
"$py" - "$(cat vdrc.grid.where)" <<'PY' || say "vdrc.grid: the checkpoint is not just after a sample at a whole cycle"
import re, sys
m = re.match(r"measurement, (\d+) of \d+ samples taken", sys.argv[1])
sys.exit(0 if m and int(m.group(1)) > 1 and (int(m.group(1)) - 1) % 10 == 0 else 1)
PY
[ "$fail" -eq 0 ] && echo "vdrc.grid: split at ($(cat vdrc.grid.where)), on the sample grid: resumed = whole"
fail=$((fail | was))

# ---- 2. T1 + T2 ------------------------------------------------------------------------------------------
was=$fail; fail=0
"$bin" run --quiet --json --cycles 60 --warmup 300 --seed 5 --out t1.out --save-state t1.ckpt >t1.json 2>/dev/null ||
  say "T1 run failed"
cp t1.ckpt t1.orig.ckpt
resumed t1 vdrc.whole --cycles 90 --save-state t1.ckpt
cmp -s t1.ckpt t1.orig.ckpt && say "T1 + T2: --save-state of the resumed run did not rewrite the checkpoint"
# The checkpoint after T1 + T2 is the whole run's: resumed for 0 more cycles, it gives the same again.
"$bin" run --quiet --json --resume t1.ckpt >t1.again.json 2>/dev/null || say "resume of a resumed run's checkpoint failed"
same_json vdrc.whole.json t1.again.json || say "the resumed run's own checkpoint does not give its result"
[ "$fail" -eq 0 ] && echo "T1 = 60 cycles resumed with --cycles 90 = the 150-cycle run"
fail=$((fail | was))

# ---- 3. a Ctrl-C from outside, at whatever point it lands ---------------------------------------------
# (A background job of a script ignores SIGINT: python puts the default back before exec'ing the run.)
long=(--cycles 60000 --warmup 300 --seed 5)
"$bin" run --quiet --json "${long[@]}" >long.whole.json 2>/dev/null || say "long: whole run failed"
"$py" -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])' \
  "$bin" run --quiet --json "${long[@]}" --save-state long.ckpt --checkpoint-every 2000 >long.int.json 2>long.int.err &
pid=$!
for _ in $(seq 1 200); do [ -f long.ckpt ] && break; sleep 0.02; done
sleep 0.2
kill -INT $pid 2>/dev/null
wait $pid; rc=$?
if [ "$rc" -eq 130 ]; then
  ls -a | grep -q '\.tmp\.' && say "long: temporary files left after SIGINT"
  "$bin" run --quiet --json --resume long.ckpt >long.json 2>/dev/null || say "long: resume failed"
  same_json long.whole.json long.json && echo "long: Ctrl-C from outside ($(sed -n 's/.*last checkpoint (\(.*\))$/\1/p' long.int.err)), resumed = whole" ||
    say "long: resumed run --json differs from the whole run"
elif [ "$rc" -eq 0 ]; then
  echo "long: the run finished before the Ctrl-C arrived (nothing to resume; not a failure)"
else
  say "long: interrupted run exited $rc ($(cat long.int.err))"
fi

# ---- 4. bad input ----------------------------------------------------------------------------------------
good=vdrc.k60.ckpt
head -c 600 "$good" >trunc.ckpt
cp "$good" corrupt.ckpt; printf '\x5a' | dd of=corrupt.ckpt bs=1 seek=2000 conv=notrunc 2>/dev/null
cp "$good" version.ckpt; printf '\x09' | dd of=version.ckpt bs=1 seek=8 conv=notrunc 2>/dev/null
"$bin" run --quiet --cycles 5 --warmup 30 --save-state noout.ckpt >/dev/null 2>&1 || say "run without --out failed"
mkdir adir
before=$(ls -a | sort)
bad() {  # bad EXPECTED_TEXT ARGS...
  local want="$1"; shift
  $runner "$bin" run --quiet "$@" >bad.out 2>bad.err
  local rc=$? lines; lines=$(grep -c '' bad.err)
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ] || ! grep -qF -- "$want" bad.err || [ -s bad.out ]; then
    say "run $* -> rc=$rc lines=$lines stderr='$(cat bad.err)' (want '$want')"
  fi
  rm -f bad.out bad.err
}
bad "--gamma cannot be given with --resume (the parameters come from the checkpoint; allowed: --cycles" \
  --resume "$good" --gamma 3
bad "--seed cannot be given with --resume" --resume "$good" --seed 2
bad "--preset cannot be given with --resume" --resume "$good" --preset paper-default
bad "--config cannot be given with --resume" --resume "$good" --config x.toml
bad "--validate cannot be given with --resume" --resume "$good" --validate
bad "--cycles -5: with --resume" --resume "$good" --cycles -5
bad "--resume missing.ckpt: no such file" --resume missing.ckpt
bad "--resume trunc.ckpt: truncated" --resume trunc.ckpt
bad "--resume corrupt.ckpt: checksum mismatch" --resume corrupt.ckpt
fmt_version=$(sed -n 's/.*kCheckpointFormat = \([0-9]*\);.*/\1/p' "$src_dir/src/include/microbed/checkpoint.hpp")
bad "--resume version.ckpt: checkpoint format version 9; this microbed reads version $fmt_version" --resume version.ckpt
bad "--resume vdrc.whole.json: not a microbed checkpoint" --resume vdrc.whole.json
bad "--resume '': needs a checkpoint file" --resume ""
bad "--checkpoint-every '0': must be a number of cycles > 0" --cycles 5 --save-state s.ckpt --checkpoint-every 0
bad "--checkpoint-every '-1': must be a number of cycles > 0" --cycles 5 --save-state s.ckpt --checkpoint-every -1
bad "--checkpoint-every 'nan': must be a number of cycles > 0" --cycles 5 --save-state s.ckpt --checkpoint-every nan
bad "--checkpoint-every 'abc': must be a number of cycles > 0" --cycles 5 --save-state s.ckpt --checkpoint-every abc
bad "--checkpoint-every needs --save-state FILE" --cycles 5 --checkpoint-every 1
bad "--save-state 'nodir/s.ckpt': folder 'nodir' does not exist" --cycles 5 --save-state nodir/s.ckpt
bad "--save-state 'adir': is a folder" --cycles 5 --save-state adir
# A folder the binary cannot write into, as root too (tests/e2e/lib/readonly.sh).
mkdir ro
if readonly_setup ro "$bin"; then
  echo "read-only folder: $READONLY_HOW"
  runner=readonly_run
  bad "--save-state 'ro/s.ckpt'" --cycles 5 --save-state ro/s.ckpt
  runner=command
else
  echo "SKIP: --save-state into a read-only folder: $READONLY_WHY"; skipped="--save-state into a read-only folder"
fi
chmod 755 ro; rmdir ro
bad "--out newdir: the checkpoint noout.ckpt has no r sequence and time series" --resume noout.ckpt --out newdir
[ "$(ls -a | sort)" = "$before" ] || say "failing runs wrote files: $(diff <(echo "$before") <(ls -a | sort))"

[ "$fail" -ne 0 ] && exit 1
if [ -n "$skipped" ]; then echo "SKIP: checkpoint: everything else passed; not run here: $skipped"; exit 77; fi
echo "checkpoint: all checks passed"
exit 0
