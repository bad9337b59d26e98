#!/usr/bin/env bash
# Faults: kill -9 during `sweep --out` and `render frames --out` leaves no half-written file
# visible (every visible file is complete; temporary names start with '.'); a full disk (a 64 KiB tmpfs)
# makes `run --out` fail clearly (non-zero exit, one error line, no partial file, no temp file left);
# SIGINT in run, sweep, figures, render frames and explore (under tmux) exits cleanly: no
# core-dumping signal, no temporary file left, and for explore the terminal restored.
#
# usage: hardening_faults.sh MICROBED_BINARY SOURCE_DIR
set -uo pipefail
bin="$1"
tmp=$(mktemp -d)
mnt=""
sock="mbfault$$"
cleanup() {
  jobs -p | xargs -r kill -9 2>/dev/null
  [ -n "$mnt" ] && umount "$mnt" 2>/dev/null
  tmux -L "$sock" kill-server 2>/dev/null
  rm -rf "$tmp"
}
trap cleanup EXIT
cd "$tmp"
fails=0
skipped=""  # parts that could not run here: the test then exits 77 (ctest: skipped) unless something failed
skip() { echo "SKIP: $*"; skipped="$skipped${skipped:+; }$*"; }
fail() { echo "FAIL $*"; fails=$((fails + 1)); }
ok() { echo "ok   $*  [${SECONDS}s]"; }
has_render=0; "$bin" render frames --help >/dev/null 2>&1 && has_render=1
has_tui=0; "$bin" explore --help >/dev/null 2>&1 && has_tui=1

# Every visible (non-dot) regular file under $1 must be complete for its type (one python3 for all).
check_complete() {
  local dir="$1" what="$2" out
  out=$(python3 - "$dir" <<'PY'
import ast, json, os, sys
bad = []
for root, dirs, files in os.walk(sys.argv[1]):
    for name in files:
        if name.startswith('.'):
            continue
        f = os.path.join(root, name)
        try:
            b = open(f, 'rb').read()
            if name.endswith('.json'):
                json.loads(b)
            elif name.endswith('.jsonl'):
                for line in b.decode().splitlines():
                    json.loads(line)
                assert b.endswith(b'\n') or not b
            elif name.endswith('.csv'):
                assert b.endswith(b'\n'), 'no final newline'
            elif name.endswith('.png'):
                assert b[-8:-4] == b'IEND', 'no IEND chunk'
            elif name.endswith('.npy'):
                assert b[:6] == b'\x93NUMPY'
                hl = b[8] | (b[9] << 8)
                h = ast.literal_eval(b[10:10 + hl].decode())
                n = 1
                for x in h['shape']:
                    n *= x
                assert len(b) == 10 + hl + 8 * n, 'truncated'
        except Exception as e:
            bad.append(f'{f} ({type(e).__name__}: {e})'[:200])
print('\n'.join(bad))
PY
)
  if [ -n "$out" ]; then
    while IFS= read -r l; do fail "$what: incomplete visible file: $l"; done <<<"$out"
    return 1
  fi
  return 0
}
# Start a command in the background with SIGINT at its default disposition (a non-interactive shell
# starts background jobs with SIGINT ignored, which would hide the command's own behaviour).
spawn() {
  exec python3 -c 'import os, signal, sys; signal.signal(signal.SIGINT, signal.SIG_DFL); os.execvp(sys.argv[1], sys.argv[1:])' "$@"
}
no_temp_left() {  # $1 dir, $2 label
  local left
  left=$(find "$1" -name '.*' -type f 2>/dev/null | head -5)
  if [ -n "$left" ]; then fail "$2: temporary files left: $(echo $left)"; else ok "$2: no temporary file left"; fi
}
core_signal() {  # exit statuses of core-dumping signals: SIGQUIT ILL ABRT BUS FPE SEGV
  case "$1" in 131|132|134|135|136|139) return 0 ;; esac
  return 1
}

# ---- kill -9 during sweep --out ------------------------------------------------------------------
# Wait (generously, up to 120 s: the machine may be loaded) until $2 holds at least $3 visible files
# matching $4, or process $1 ends. The kill then comes while work exists, whatever the machine's speed.
wait_for_files() {
  local pid="$1" dir="$2" want="$3" pat="$4" waited=0
  while [ "$(find "$dir" -type f -name "$pat" ! -name '.*' 2>/dev/null | wc -l)" -lt "$want" ] && kill -0 "$pid" 2>/dev/null \
    && [ $waited -lt 1200 ]; do sleep 0.1; waited=$((waited + 1)); done
}
# Killed once just after the first finished point, once after a few (points of different lengths are
# being written then).
for want in 1 4; do
  d="sweep-$want"
  "$bin" sweep --out "$d" --gamma 2:20:4 --cycles 100:40000:6 --n 10 --warmup 300 -j 2 -q >/dev/null 2>&1 &
  pid=$!
  wait_for_files $pid "$d" $want 'p[0-9]*.json'  # finished point files
  alive=0; kill -0 $pid 2>/dev/null && alive=1
  kill -9 $pid 2>/dev/null
  wait $pid 2>/dev/null
  nvis=$(find "$d" -type f ! -name '.*' 2>/dev/null | wc -l)
  npts=$(find "$d" -type f -name 'p[0-9]*.json' 2>/dev/null | wc -l)
  if [ $alive = 0 ]; then fail "sweep: finished before the kill (workload too small)"
  elif [ "$npts" -lt $want ]; then fail "sweep: only $npts finished points after 120 s, no work to check"
  elif check_complete "$d" "sweep killed after $want points"; then
    ok "sweep killed -9 with work done: $nvis visible files, all complete"
  fi
done

# ---- kill -9 during render frames --out -----------------------------------------------------------
if [ $has_render = 1 ]; then
  for want in 1 5; do
    d="frames-$want"
    "$bin" render frames --out "$d" --frames 100000 --every 0.05 --size 320x180 --n 5 >/dev/null 2>&1 &
    pid=$!
    wait_for_files $pid "$d" $want '*.png'
    alive=0; kill -0 $pid 2>/dev/null && alive=1
    kill -9 $pid 2>/dev/null
    wait $pid 2>/dev/null
    npng=$(find "$d" -name '*.png' ! -name '.*' 2>/dev/null | wc -l)
    if [ $alive = 0 ]; then fail "render frames: finished before the kill"
    elif [ "$npng" -lt $want ]; then fail "render frames: only $npng PNGs after 120 s, no work to check"
    elif check_complete "$d" "render frames killed after $want frames"; then
      ok "render frames killed -9 with work done: $npng visible PNGs, all complete"
    fi
  done
else
  skip "render frames kill -9: no renderer in this build"
fi

# ---- full disk: run --out on a 64 KiB tmpfs ------------------------------------------------------
mkdir -p full
if mount -t tmpfs -o size=64k tmpfs full 2>/dev/null; then
  mnt="$tmp/full"
  err=$("$bin" run --out full/r --n 10 --cycles 300 --warmup 200 --quiet 2>&1 >/dev/null)
  rc=$?
  err=$(printf '%s' "$err" | grep -v ': warning: ')  # a run's physics warnings are not errors
  nl=$(printf '%s' "$err" | grep -c .)
  if [ $rc -eq 0 ]; then fail "full disk: run --out exited 0"
  elif core_signal $rc; then fail "full disk: run --out died with status $rc"
  else ok "full disk: run --out exits $rc"; fi
  if [ "$nl" -ne 1 ] || ! printf '%s' "$err" | grep -qiE 'no space|cannot write'; then
    fail "full disk: want one error line naming the problem, got $nl: $(printf '%s' "$err" | head -c 300)"
  else
    ok "full disk: one error line: $err"
  fi
  [ -e full/r/summary.json ] && fail "full disk: summary.json (the completeness mark) exists after a failed run"
  check_complete full "full disk" && ok "full disk: every visible file is complete ($(ls full/r 2>/dev/null | tr '\n' ' '))"
  no_temp_left full "full disk"
  umount "$mnt" && mnt=""
else
  skip "full-disk test: cannot mount a tmpfs here (needs root / CAP_SYS_ADMIN)"
fi

# ---- SIGINT in every command ----------------------------------------------------------------------
sigint() {  # label, delay, out dir to check, command...
  local label="$1" delay="$2" dir="$3"
  shift 3
  spawn "$@" </dev/null >/dev/null 2>"$tmp/sigint.err" &
  local pid=$!
  sleep "$delay"
  if ! kill -0 $pid 2>/dev/null; then fail "$label: finished before SIGINT (test workload too small)"; wait $pid; return; fi
  kill -INT $pid 2>/dev/null
  local waited=0
  # Generous (60 s): a clean exit takes well under a second, but the machine may be loaded.
  while kill -0 $pid 2>/dev/null && [ $waited -lt 600 ]; do sleep 0.1; waited=$((waited + 1)); done
  if kill -0 $pid 2>/dev/null; then
    fail "$label: still running 60 s after SIGINT"
    kill -9 $pid
    wait $pid 2>/dev/null
    return
  fi
  wait $pid
  local rc=$?
  if core_signal $rc; then fail "$label: exit status $rc after SIGINT (a crash)"; else ok "$label: SIGINT -> exit status $rc"; fi
  [ -n "$dir" ] && no_temp_left "$dir" "$label"
  [ -n "$dir" ] && check_complete "$dir" "$label"
}
sigint "run" 0.5 "run-out" "$bin" run --out run-out --n 10 --cycles 1e8 --quiet
sigint "sweep" 0.8 "sweep-int" "$bin" sweep --out sweep-int --gamma 2:20:4 --n 3 --cycles 1e8 --warmup 300 -j 2 -q
# figures at full statistics (~1.5 min): --quick finishes in ~1.5 s on this machine, too close to the delay.
sigint "figures" 1.5 "fig-int" "$bin" figures --out fig-int -j 2 -q
if [ $has_render = 1 ]; then
  sigint "render frames" 1.0 "frames-int" "$bin" render frames --out frames-int --frames 100000 --every 0.05 --size 320x180 --n 5
else
  skip "render frames SIGINT: no renderer in this build"
fi

if [ $has_tui = 1 ] && command -v tmux >/dev/null; then
  # explore under a private tmux server; after it exits the pane reports its exit status and the
  # terminal modes (stty) and whether the alternate screen is still on.
  tmux -L "$sock" -f /dev/null new-session -d -x 100 -y 32 \
    "cd $tmp; stty -a > $tmp/stty.before; MICROBED_ASSETS=$2/assets $bin explore --out $tmp/explore-out; echo \$? > $tmp/explore.rc; stty -a > $tmp/stty.after; sleep 30"
  sleep 2.5
  tmux -L "$sock" send-keys C-c
  waited=0
  while [ ! -s "$tmp/explore.rc" ] && [ $waited -lt 100 ]; do sleep 0.1; waited=$((waited + 1)); done
  sleep 0.3
  if [ ! -s "$tmp/explore.rc" ]; then
    fail "explore: still running 10 s after Ctrl-C"
  else
    rc=$(cat "$tmp/explore.rc")
    if core_signal "$rc"; then fail "explore: exit status $rc after Ctrl-C"; else ok "explore: Ctrl-C -> exit status $rc"; fi
    for mode in icanon echo; do
      if grep -qE "(^| )-$mode( |$)" "$tmp/stty.after"; then fail "explore: terminal left with -$mode after Ctrl-C"; fi
    done
    alt=$(tmux -L "$sock" display -p '#{alternate_on}' 2>/dev/null)
    [ "$alt" = 1 ] && fail "explore: the alternate screen is still on after Ctrl-C"
    diff <(tr ' ' '\n' <"$tmp/stty.before" | sort) <(tr ' ' '\n' <"$tmp/stty.after" | sort) >/dev/null \
      && ok "explore: terminal modes restored (stty -a identical before and after)" \
      || fail "explore: stty -a differs after Ctrl-C"
    [ -d "$tmp/explore-out" ] && no_temp_left "$tmp/explore-out" "explore"
  fi
else
  skip "explore SIGINT: no dashboard in this build or no tmux"
fi

if [ $fails -ne 0 ]; then echo "hardening_faults: $fails FAIL"; exit 1; fi
if [ -n "$skipped" ]; then echo "SKIP: hardening_faults: everything else passed; not run here: $skipped"; exit 77; fi
echo "hardening_faults: all passed"
