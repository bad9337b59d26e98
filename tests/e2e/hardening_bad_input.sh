#!/usr/bin/env bash
# Bad input, table-driven: every option of every command with out-of-range, non-numeric,
# NaN/inf, empty and huge values must give ONE line on stderr that names the option, and exit status 2.
#
# The table: one row per line, fields separated by ' | ':
#   command | arguments (bash words) | expected substring of the error line | xfail reason (optional)
# Rows with an xfail reason are known findings (reported in docs/HARDENING.md): they are run, and they
# must still fail in the recorded way; when one starts passing the test says so (XPASS), so the mark is
# removed once the owner fixes it. The run options shared by run, sweep, render frames/spacetime and
# explore are expanded from one list (RUNOPT rows). explore needs a terminal: its rows run under script(1).
#
# usage: hardening_bad_input.sh MICROBED_BINARY SOURCE_DIR
set -uo pipefail
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
has_render=0; "$bin" render frames --help >/dev/null 2>&1 && has_render=1
has_tui=0; "$bin" explore --help >/dev/null 2>&1 && has_tui=1
# Rows of a command this build lacks cannot run: reported with SKIP, and the script exits 77 unless a row failed.
skipped=""
[ $has_render = 1 ] || { echo "SKIP: the render rows: no renderer in this build"; skipped="render"; }
[ $has_tui = 1 ] || { echo "SKIP: the explore rows: no dashboard in this build"; skipped="$skipped${skipped:+, }explore"; }

# Bad values for every run option: option | value kinds... (the out-of-range value is option-specific).
runopts=(
  "n|0"  "law|fast"  "r|1.5"  "eps|0"  "vc|-1"  "gamma|0"  "g-scale|0"  "a0|-1"  "cycles|0"  "warmup|-1"
  "samples-per-cycle|0"  "tc|-1"  "contact|sticky"  "seed|-1"  "r-bins|0"  "v-bins|0"  "v-range|-1"
)
table() {
  # ---- run options, for every command that takes them
  local cmds=("run" "sweep")
  [ $has_render = 1 ] && cmds+=("render frames" "render spacetime")
  [ $has_tui = 1 ] && cmds+=("explore")
  for c in "${cmds[@]}"; do
    for o in "${runopts[@]}"; do
      local name="${o%%|*}" range="${o#*|}"
      local vals=("$range" abc nan inf -inf "''" 1e999 99999999999999999999999)
      # render/explore parse run options with the same cli::add_run_options + resolve: fewer values
      case "$c" in render*|explore) vals=("$range" abc nan "''" 99999999999999999999999) ;; esac
      for v in "${vals[@]}"; do
        case "$name:$v" in law:abc|contact:abc) continue ;; esac  # the same as the out-of-range word
        echo "$c | --$name $v | --$name"
      done
    done
    echo "$c | --preset nosuch | --preset"
    echo "$c | --preset '' | --preset"
    echo "$c | --config /nonexistent.toml | /nonexistent.toml"
    echo "$c | --config '' | --config"
    echo "$c | --law random | --r-pdf"
    echo "$c | --law random --r-pdf /nonexistent.csv | /nonexistent.csv"
    echo "$c | --r-pdf '' | --r-pdf"
    echo "$c | --no-such-option | --no-such-option"
  done
  cat <<'ROWS'
run | --out '' | --out
run | --out /proc/microbed-no | /proc/microbed-no
sweep | --jobs abc | --jobs
sweep | --jobs -1 | --jobs
sweep | --jobs nan | --jobs
sweep | --jobs 1e999 | --jobs
sweep | --jobs '' | --jobs
sweep | --jobs 99999999999999999999 | --jobs
sweep | --shard 0/1 | --shard
sweep | --shard 2/1 | --shard
sweep | --shard 1/0 | --shard
sweep | --shard abc | --shard
sweep | --shard '' | --shard
sweep | --shard 1/99999999999999999999 | --shard
sweep | --out '' | --out
sweep | --out /proc/microbed-no | /proc/microbed-no
sweep | --csv '' | --csv
sweep | --jsonl '' | --jsonl
sweep | --gamma 1:10:0 | --gamma
sweep | --gamma 1:10:abc | --gamma
sweep | --gamma log:0:10:3 | --gamma
sweep | --gamma 1:10:99999999999 | --gamma
sweep | --gamma , | --gamma
sweep | --n 1:10:1e9 | --n
merge |  | missing DIR...
merge | --out x.csv | missing DIR...
merge | --out x.csv /nonexistent-dir | /nonexistent-dir
merge | --out x.csv --format xml . | --format
merge | --out x.csv --format '' . | --format
figures |  | --out
figures | --out '' | --out
figures | --out /proc/microbed-no | /proc/microbed-no
figures | --out f --jobs abc | --jobs
figures | --out f --jobs -1 | --jobs
figures | --out f --jobs nan | --jobs
figures | --out f --jobs '' | --jobs
figures | --out f --jobs 1e999 | --jobs
figures | --out f --jobs 99999999999999999999 | --jobs
figures | --out f --fig7-gammas 0,2 | --fig7-gammas
figures | --out f --fig7-gammas abc | --fig7-gammas
figures | --out f --fig7-gammas -3 | --fig7-gammas
figures | --out f --fig7-gammas '' | --fig7-gammas
bench | --seconds 0 | --seconds
bench | --seconds -1 | --seconds
bench | --seconds abc | --seconds
bench | --seconds nan | --seconds
bench | --seconds inf | --seconds
bench | --seconds '' | --seconds
bench | --seconds 1e999 | --seconds
bench | --case no-such-case --seconds 0.01 | --case
bench | --repeat 0 --seconds 0.01 | --repeat
bench | --repeat 1.5 --seconds 0.01 | --repeat
bench | --repeat abc --seconds 0.01 | --repeat
bench | --repeat 5000 --seconds 0.01 | --repeat
nosuchcommand |  | nosuchcommand
rnu | --gamma 5 | did you mean run?
run | --gama 5 | unknown option '--gama' (did you mean --gamma?)
run | --gamma 5 --gamma 6 | option --gamma given 2 times
run | --law VDRX | did you mean vdrc?
sweep | --gamma 2 --gama 5 | did you mean --gamma?
figures | --out f --quik | did you mean --quick?
ROWS
  if [ $has_render = 1 ]; then
    cat <<'ROWS'
render |  | render
render | nosuch | nosuch
render frames | --frames 0 | --frames
render frames | --frames -1 | --frames
render frames | --frames abc | --frames
render frames | --frames nan | --frames
render frames | --frames '' | --frames
render frames | --frames 1e999 | --frames
render frames | --frames 99999999999999999999 | --frames
render frames | --every 0 | --every
render frames | --every -1 | --every
render frames | --every abc | --every
render frames | --every nan | --every
render frames | --every inf | --every
render frames | --every '' | --every
render frames | --every 1e999 | --every
render frames | --size 0x0 | --size
render frames | --size abc | --size
render frames | --size '' | --size
render frames | --size 99999999999x720 | --size
render frames | --size nanxnan | --size
render frames | --size -1280x720 | --size
render frames | --out '' | --out
render frames | --out /proc/microbed-no | /proc/microbed-no
render frames | --fps 0 | --fps
render frames | --fps abc | --fps
render frames | --fps nan | --fps
render frames | --fps 1e999 | --fps
render frames | --fps '' | --fps
render frames | --scale nonsense | --scale
render frames | --scale '' | --scale
render frames | --msaa 3 | --msaa
render frames | --msaa abc | --msaa
render frames | --msaa '' | --msaa
render frames | --msaa 99999999999999999999 | --msaa
render frames | --mp4 '' | --mp4
render spacetime | --size 0x0 | --size
render spacetime | --size abc | --size
render spacetime | --size '' | --size
render spacetime | --size 99999999999x720 | --size
render spacetime | --out '' | --out
render spacetime | --out /nonexistent-dir/x.png | /nonexistent-dir
render spacetime | --per-cycle 1 | --per-cycle
render spacetime | --per-cycle abc | --per-cycle
render spacetime | --per-cycle nan | --per-cycle
render spacetime | --per-cycle '' | --per-cycle
render spacetime | --per-cycle 1e999 | --per-cycle
render spacetime | --per-cycle 99999999999999999999 | --per-cycle
render spacetime | --colour nonsense | --colour
render spacetime | --colour '' | --colour
ROWS
  fi
  if [ $has_tui = 1 ]; then
    cat <<'ROWS'
explore | --speed -1 | --speed
explore | --speed abc | --speed
explore | --speed nan | --speed
explore | --speed inf | --speed
explore | --speed '' | --speed
explore | --speed 1e999 | --speed
explore | --out '' | --out
explore | --out /proc/microbed-no | /proc/microbed-no
ROWS
  fi
}

# Known findings (docs/HARDENING.md): bash extglob patterns matched against "command arguments", each
# with its reason, separated by " :: ". Kept next to the table so a fix shows up as XPASS and the mark is then removed.
shopt -s extglob
xfail_patterns=(
  # none open; the form is:  "sweep --@(n|gamma) 0 :: sweep: what is wrong"
)
xfail_reason() {
  local key="$1" e
  for e in "${xfail_patterns[@]}"; do
    # shellcheck disable=SC2053
    if [[ "$key" == ${e%% :: *} ]]; then echo "${e#* :: }"; return; fi
  done
}

check_row() {  # prints one result line: PASS/FAIL/XFAIL/XPASS
  local cmd="$1" args="$2" want="$3" key="$1 $2"
  local reason
  reason=$(xfail_reason "$key")
  local out err rc
  if [ "$cmd" = explore ]; then
    # A terminal (explore refuses to start without one). The limit only ends a dashboard that accepted
    # the value (it would run forever); a refusal takes milliseconds, so 30 s is generous on a loaded box.
    out=$(TERM=xterm timeout -s KILL 30 script -qec "$bin explore $args 2>$PWD/err" /dev/null </dev/null 2>/dev/null)
    rc=$?
    err=$(cat "$PWD/err" 2>/dev/null); rm -f "$PWD/err"
  else
    eval "set -- $args"
    err=$(timeout -s KILL 30 "$bin" $cmd "$@" </dev/null 2>&1 >/dev/null)  # as above: only ends an accepted run
    rc=$?
  fi
  local lines problem=""
  lines=$(printf '%s' "$err" | grep -c .)
  if [ $rc -eq 137 ]; then problem="accepted: still running at the time limit"
  elif [ $rc -ne 2 ]; then problem="exit $rc, want 2"
  elif [ "$lines" -ne 1 ]; then problem="$lines lines on stderr, want 1"
  elif ! printf '%s' "$err" | grep -qiF -- "$want"; then problem="message does not name '$want'"
  fi
  local shown
  shown=$(printf '%s' "$err" | head -c 300 | tr '\n\r' '  ')
  if [ -z "$problem" ]; then
    if [ -n "$reason" ]; then echo "XPASS microbed $key  (marked: $reason) -- remove the mark"; else echo "PASS  microbed $key"; fi
  else
    if [ -n "$reason" ]; then echo "XFAIL microbed $key: $problem ($reason)"; else echo "FAIL  microbed $key: $problem; stderr: $shown"; fi
  fi
}

results="$tmp/results"
table >"$tmp/rows"
n=$(grep -c . "$tmp/rows")
worker() {  # rows k, k+2, k+4, ... each in its own scratch folder
  local k=$1 i=0 row cmd args want
  mkdir -p "$tmp/w$k" && cd "$tmp/w$k" || exit 1
  while IFS= read -r row; do
    i=$((i + 1))
    [ $(((i - 1) % 2)) -eq "$k" ] || continue
    cmd=${row%% | *}; row=${row#* | }
    args=${row%% | *}; want=${row#* | }
    check_row "$cmd" "$args" "$want"
  done <"$tmp/rows" >"$results.$k"
}
worker 0 & worker 1 & wait
cat "$results".0 "$results".1 >"$results"
pass=$(grep -c '^PASS' "$results"); fail=$(grep -c '^FAIL' "$results")
xf=$(grep -c '^XFAIL' "$results"); xp=$(grep -c '^XPASS' "$results")
grep -E '^(FAIL|XPASS)' "$results"
[ "${VERBOSE:-0}" = 1 ] && grep '^XFAIL' "$results"
echo "hardening_bad_input: $n rows: $pass pass, $fail FAIL, $xf expected failures (known findings), $xp XPASS"
{ [ "$fail" -eq 0 ] && [ "$xp" -eq 0 ]; } || exit 1
if [ -n "$skipped" ]; then echo "SKIP: hardening_bad_input: every other row passed; not run here: $skipped"; exit 77; fi
