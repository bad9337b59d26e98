#!/usr/bin/env bash
# End-to-end test of `microbed explore`: drives the real program under a private tmux server (works
# without a terminal, e.g. in CI). Checks: no-terminal refusal, panels appear, a key changes Γ and the
# status line shows it, frames drawn (the fps and key latencies are printed, not judged: speed numbers
# live in docs/TUI.md and tests/bench), flat-out responsiveness, resize to tiny and back,
# `?` help, saving data, `q` quits with 0 and the alternate screen off, Ctrl-C and a crash signal
# restore the terminal, NO_COLOR and --ascii degrade the output; compare mode (two laws, ] for both,
# R twice records PNGs, compact at 80x24, too small at 40x10, bad --compare). Prints every screen it checks.
set -uo pipefail
BIN=${1:?usage: tui_explore.sh MICROBED_BINARY [SOURCE_DIR]}
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
command -v tmux >/dev/null || { echo "tui_explore: tmux is not installed (scripts/setup installs it)"; exit 1; }

SOCK=microbed-test-$$
WORK=$(mktemp -d)
# One tmux server per session (private sockets): tmux 3.3 can crash when a second session is
# created on a server whose windows were resized by hand.
SESSIONS=()
tm() { local s=$1; shift; tmux -L "$SOCK-$s" "$@"; }
cleanup() { for s in "${SESSIONS[@]}"; do tm "$s" kill-server 2>/dev/null; done; rm -rf "$WORK"; }
trap cleanup EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }
ok() { echo "ok: $*"; }
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
cap() { tm "$1" capture-pane -p -t "$1"; }
show() { echo "----- screen ($1): $2"; cap "$1"; echo "-----"; }
# wait_for TARGET TEXT [TIMEOUT_S]: poll the pane until TEXT appears. The deadline is the given one times
# WAIT_SCALE (6): generous, so a loaded machine delays the test but never fails it.
WAIT_SCALE=${MICROBED_TUI_WAIT_SCALE:-6}
wait_for() {
  local t=$1 pat=$2 end=$(( $(now_ms) + ${3:-10} * 1000 * WAIT_SCALE ))
  while (( $(now_ms) < end )); do
    cap "$t" | grep -qF -- "$pat" && return 0
    sleep 0.03
  done
  return 1
}
# resized TARGET WxH TEXT TIMEOUT_S WHAT: resize the window, expect TEXT on it (ok/fail WHAT), show the screen.
resized() {
  local t=$1 w=${2%x*} h=${2#*x}
  tm "$t" resize-window -t "$t" -x "$w" -y "$h"
  if wait_for "$t" "$3" "$4"; then ok "$2: $5"; else fail "$2: no $5"; fi
  show "$t" "resized to $2"
}
wait_gone() {
  local t=$1 pat=$2 end=$(( $(now_ms) + ${3:-10} * 1000 * WAIT_SCALE ))
  while (( $(now_ms) < end )); do
    cap "$t" | grep -qF -- "$pat" || return 0
    sleep 0.03
  done
  return 1
}
# A session running an interactive shell with a known environment.
new_shell() {  # NAME TERM [extra env...]
  local name=$1 term=$2
  shift 2
  SESSIONS+=("$name")
  # The sanitizer settings of scripts/test (leak suppressions for ncurses/Mesa) pass through env -i.
  local keep=()
  for v in ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS; do [ -n "${!v:-}" ] && keep+=("$v=${!v}"); done
  tm "$name" -f /dev/null new-session -d -s "$name" -x 120 -y 40 \
    env -i PATH="$PATH" HOME="$WORK" TERM="$term" LANG=C.UTF-8 "${keep[@]}" "$@" PS1='$ ' bash --norc --noprofile -i
  wait_for "$name" '$' 5 || fail "shell did not start in $name"
}
run_in() { tm "$1" send-keys -t "$1" "cd $WORK && $2; echo EXIT=\$?" Enter; }

# ---- 1. without a terminal: one line, exit 2; --help still works --------------------------------
out=$("$BIN" explore </dev/null 2>&1 >/dev/null); rc=$?
echo "no terminal: rc=$rc, stderr: $out"
[ $rc -eq 2 ] || fail "explore without a terminal exited $rc, want 2"
[ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] || fail "explore without a terminal printed more than one line"
grep -q "needs a terminal" <<<"$out" || fail "no-terminal message"
"$BIN" explore --help </dev/null >"$WORK/explore_help.txt" 2>&1; grep -q -- "--speed" "$WORK/explore_help.txt" || fail "explore --help"
"$BIN" explore --gamma -1 </dev/null >/dev/null 2>"$WORK/err"; rc=$?
[ $rc -eq 2 ] || fail "explore --gamma -1 exited $rc, want 2"
echo "bad option: rc=$rc: $(head -c 300 "$WORK/err")"
for bad in "--speed -5" "--no-such-option" "--n abc"; do
  "$BIN" explore $bad </dev/null >/dev/null 2>"$WORK/err"; rc=$?
  echo "explore $bad: rc=$rc: $(head -1 "$WORK/err")"
  [ $rc -eq 2 ] || fail "explore $bad exited $rc, want 2"
  [ "$(wc -l <"$WORK/err")" -eq 1 ] || fail "explore $bad: not one line"
done

# ---- 2. the dashboard in a UTF-8, 256-colour terminal -------------------------------------------
new_shell main xterm-256color
# A terminal type ncurses does not know: one line, exit 2 (not an exit inside ncurses).
run_in main "TERM=no-such-term \"$BIN\" explore"
wait_for main "EXIT=2" 5 && ok "unknown TERM: exit 2" || fail "unknown TERM did not exit 2"
cap main | grep -qF "cannot drive this terminal (TERM=no-such-term)" || fail "unknown TERM message"
tm main send-keys -t main "clear" Enter
wait_gone main "EXIT=2" 3
run_in main "\"$BIN\" explore --seed 3 --speed 5"
if wait_for main "PDF of r" 10; then ok "dashboard up"; else fail "dashboard did not appear"; fi
sleep 1.5
show main "startup"
screen=$(cap main)
for p in "column follow" "space-time" "observables since" "PDF of v" "PDF of r" "N=10" "vdrc ε=0.920" "Γ=10.00" \
         "g=1e-4 g0" "RUNNING 5 cyc/s" "? help" "λ =" "τ_D f ="; do
  grep -qF -- "$p" <<<"$screen" || fail "startup screen lacks '$p'"
done
LC_ALL=C grep -q $'\xe2[\xa0-\xa3]' <<<"$screen" && ok "braille in the space-time strip" || fail "no braille on a UTF-8 terminal"
tm main capture-pane -e -p -t main | grep -q $'\e\\[3[1-7]m\|\e\\[38;5;' && ok "colours on" || fail "no colour escapes on xterm-256color"
[ "$(tm main display -p -t main '#{alternate_on}')" = 1 ] && ok "alternate screen on while running" || fail "alternate screen not on"
# Frames are being drawn: the status line's frame rate is there and not zero (its value is load-dependent).
fps=$(cap main | tail -1 | grep -o '[0-9]\+ fps' | grep -o '[0-9]\+')
echo "UI frames per second: ${fps:-?}"
[ "${fps:-0}" -ge 1 ] || fail "no frame rate shown (fps '${fps:-?}'): frames not drawn"

# A key changes Γ; the status line shows it, the message line says the statistics restarted.
t0=$(now_ms); tm main send-keys -t main ']'
if wait_for main "Γ=11.00" 5; then echo "key latency (']' -> status shows Γ=11.00, incl. polling): $(( $(now_ms) - t0 )) ms"; else fail "Γ did not change"; fi
wait_for main " ms " 2
echo "in-app key latency: $(cap main | tail -1 | grep -o 'key [0-9]\+ ms')"
wait_for main "statistics restarted" 2 || fail "no 'statistics restarted' message"
show main "after ] (Γ up by 1)"
cap main | head -1 | grep -qF "Γ=11.00" || fail "status line (row 1) does not show Γ=11.00"

# Flat out: the UI still answers every key (the latencies are printed; docs/TUI.md has the measured ones).
tm main send-keys -t main 'f'
wait_for main "RUNNING max" 3 || fail "f did not switch to flat out"
sleep 1
worst=0
for g in 10.90 10.80 10.70; do
  t0=$(now_ms); tm main send-keys -t main '-'
  wait_for main "Γ=$g" 3 || fail "flat out: '-' did not give Γ=$g"
  d=$(( $(now_ms) - t0 )); (( d > worst )) && worst=$d
done
echo "flat-out key latency, worst of 3 (incl. tmux polling): $worst ms"
inapp=$(cap main | tail -1 | grep -o 'key [0-9]\+ ms' | grep -o '[0-9]\+')
echo "in-app key latency flat out (key read -> command applied -> frame drawn): ${inapp:-?} ms"
[ -n "$inapp" ] || fail "flat out: the status line shows no key latency (the key's frame was not drawn)"
fps=$(cap main | tail -1 | grep -o '[0-9]\+ fps' | grep -o '[0-9]\+')
echo "UI frames per second flat out: ${fps:-?}"
[ "${fps:-0}" -ge 1 ] || fail "flat out: no frame rate shown (fps '${fps:-?}'): frames not drawn"
show main "flat out"

# Resize to tiny and back.
resized main 40x10 "terminal too small: need 64×20" 3 "too-small screen"
tm main resize-window -t main -x 120 -y 40
wait_for main "PDF of r, mark at r_c = 0.92 (CRC's) ─" 3 && ok "back to full size" || fail "panels did not come back after resize"
resized main 70x22 "PDF of r" 3 "panels (small but enough)"
tm main resize-window -t main -x 120 -y 40
wait_for main "PDF of r, mark at r_c = 0.92 (CRC's) ─" 3 || fail "panels did not come back"

# 80x24: the status line keeps the run state, t and the TC share (the rest shortened or left out), and no
# panel title is cut mid-word (each title on screen is a whole-word start of the panel's full title).
titles_whole() {  # titles_whole TMUX_NAME WHAT
  cap "$1" | python3 -c '
import re, sys
words = {  # the words of each panel title, as regexes (numbers vary)
  "column": ["column", "(follow|fixed|log)"],
  "scale": ["(follow|fixed|log)"],
  "space-time": ["space-time:", "heights", r"0\.\.\d+", "d,", "last", r"[\d.]+", "cycles"],
  "observables": ["observables", "since", r"t=[\d.]+", "cyc", r"\(\d+", r"samples\)"],
  "PDF of v": ["PDF", "of", "v", r"\(m/s\)"],
  "PDF of r": ["PDF", "of", "r,", "mark", "at", "r_c", "=", r"[\d.]+", r"\(CRC\x27s\)"],
}
bad, seen = [], 0
for line in sys.stdin:
    for t in re.findall(r"┌ (.+?) (?=[─┐])", line):
        seen += 1
        tw = t.split(" ")
        def whole(ws):
            if len(tw) > len(ws): return False
            for i, w in enumerate(tw):
                last = i == len(tw) - 1
                if not (re.fullmatch(ws[i], w) or (last and any(re.fullmatch(ws[i], w + c) for c in ",:;"))):
                    return False
            return True
        if not any(whole(ws) for ws in words.values()): bad.append(t)
print("titles:", seen, "cut mid-word:", bad)
sys.exit(1 if bad or seen < 4 else 0)
' || fail "$2: a panel title is cut mid-word (or missing)"
}
tm main resize-window -t main -x 80 -y 24
wait_for main "RUNNING" 3 && ok "80x24: RUNNING on screen" || fail "80x24: RUNNING not on screen"
sleep 0.5
show main "80x24, running"
status=$(cap main | head -1)
grep -q "t=[0-9.]* cyc" <<<"$status" || fail "80x24: the status line lacks t"
grep -q "TC [0-9.]*%" <<<"$status" || fail "80x24: the status line lacks the TC share"
titles_whole main "80x24"
tm main send-keys -t main ' '
wait_for main "PAUSED" 3 && ok "80x24: PAUSED on screen after a space" || fail "80x24: PAUSED not on screen after a space"
cap main | head -1 | grep -q "PAUSED" || fail "80x24: PAUSED is not on the status line"
show main "80x24, paused"
tm main send-keys -t main ' '
wait_for main "RUNNING" 3 || fail "80x24: a second space did not run again"
tm main resize-window -t main -x 140 -y 42
wait_for main "PDF of r, mark at r_c = 0.92 (CRC's) ─" 3 || fail "panels did not come back at 140x42"
titles_whole main "140x42"
show main "140x42"
tm main resize-window -t main -x 120 -y 40
wait_for main "PDF of r, mark at r_c = 0.92 (CRC's) ─" 3 || fail "panels did not come back"

# Help overlay; any key closes it.
tm main send-keys -t main '?'
wait_for main "keys (any key closes)" 3 && ok "help opens" || fail "? did not open the help"
show main "help overlay"
for k in "pause / run" "Gamma up / down by 1" "g_scale next" "law next / prev" "N up / down" "reset statistics" \
         "new seed" "save a PNG / the data" "record frames" "select a column" "quit"; do
  cap main | grep -qF -- "$k" || fail "help lacks '$k'"
done
tm main send-keys -t main 'z'
wait_gone main "keys (any key closes)" 3 && ok "help closes" || fail "help did not close"

# Other live controls: g, law, N, pause.
tm main send-keys -t main 'g'
wait_for main "g=1 g0" 3 || fail "g did not cycle g_scale to 1"
wait_for main "g -> 1 g0, t_c -> 1.0e-07 s (scaled)" 3 || fail "g: the message does not say t_c was rescaled"
tm main send-keys -t main 'l'
wait_for main "bizon" 3 || fail "l did not cycle the law to bizon"
tm main send-keys -t main 'N'
wait_for main "N=11" 3 || fail "N did not add a rod"
tm main send-keys -t main ' '
wait_for main "PAUSED" 3 || fail "space did not pause"
show main "after g, l, N, space"

# Save the data.
tm main send-keys -t main 'w'
wait_for main "saved " 3 || fail "w did not save"
ls "$WORK"/explore-*.json >/dev/null 2>&1 && ok "saved $(ls "$WORK"/explore-*.json | head -1 | xargs basename)" || fail "no JSON written"
python3 -c "import json,sys; d=json.load(open(sys.argv[1])); assert d['params']['n']==11 and d['params']['law']=='bizon'" \
  "$(ls "$WORK"/explore-*.json | head -1)" 2>/dev/null || fail "saved JSON content"
# ... and the space-time trace as an extended-XYZ trajectory that ASE reads (Debian's python3-ase).
xyz=$(ls "$WORK"/explore-*.xyz 2>/dev/null | head -1)
if [ -n "$xyz" ] && /usr/bin/python3 -c "
import sys, ase.io
fr = ase.io.read(sys.argv[1], index=':')
assert len(fr) >= 2 and len(fr[0]) == 11, (len(fr), len(fr[0]))
z = fr[-1].positions[:, 2]
assert all(a <= b for a, b in zip(z, z[1:])), z
print('w trajectory:', len(fr), 'frames of', len(fr[0]), 'rods')" "$xyz"; then ok "w wrote a trajectory ASE reads"; else fail "w trajectory ($xyz)"; fi

# q quits with 0 and the terminal restored.
tm main send-keys -t main 'q'
wait_for main "EXIT=0" 5 && ok "q exits 0" || fail "q did not exit 0"
[ "$(tm main display -p -t main '#{alternate_on}')" = 0 ] && ok "alternate screen off after q" || fail "alternate screen still on after q"
show main "after q"
cap main | grep -qF "explore --seed 3" || fail "the shell's screen was not restored"

# Bare `microbed` on a terminal is the dashboard too.
tm main send-keys -t main "clear" Enter
wait_gone main "EXIT=0" 3 || fail "clear"
run_in main "\"$BIN\""
if wait_for main "PDF of r" 10; then ok "bare microbed opens the dashboard"; else fail "bare microbed on a terminal: no dashboard"; fi
tm main send-keys -t main 'q'
wait_for main "EXIT=0" 5 || fail "bare microbed: q did not exit 0"

# ---- 3. Ctrl-C, monochrome (NO_COLOR) and ASCII ---------------------------------------------------
new_shell mono xterm-256color NO_COLOR=1
run_in mono "\"$BIN\" explore --ascii"
wait_for mono "PDF of r" 10 || fail "ascii dashboard did not appear"
sleep 1
show mono "--ascii with NO_COLOR=1"
s=$(cap mono)
LC_ALL=C grep -q $'[\x80-\xff]' <<<"$s" && fail "--ascii screen has non-ASCII bytes" || ok "--ascii screen is pure ASCII"
grep -qF "G=10.00" <<<"$s" || fail "ascii status line lacks G=10.00"
tm mono capture-pane -e -p -t mono | grep -q $'\e\\[3[1-7]m\|\e\\[38;5;' && fail "colour escapes with NO_COLOR" || ok "no colours with NO_COLOR"
tm mono send-keys -t mono C-c
wait_for mono "EXIT=130" 5 && ok "Ctrl-C exits 130" || fail "Ctrl-C did not exit 130"
[ "$(tm mono display -p -t mono '#{alternate_on}')" = 0 ] && ok "alternate screen off after Ctrl-C" || fail "alternate screen on after Ctrl-C"

# ---- 4. A terminal without colours, then a crash signal -------------------------------------------
new_shell crash vt100
run_in crash "\"$BIN\" explore"
wait_for crash "PDF of r" 10 || fail "dashboard on vt100 did not appear"
tm crash capture-pane -e -p -t crash | grep -q $'\e\\[3[1-7]m' && fail "colour escapes on vt100" || ok "no colours on vt100"
shell_pid=$(tm crash display -p -t crash '#{pane_pid}')
# The shell's child, from /proc (no procps needed).
app_pid=""
for d in /proc/[0-9]*; do
  [ "$(cut -d' ' -f4 "$d/stat" 2>/dev/null)" = "$shell_pid" ] && { app_pid=${d#/proc/}; break; }
done
if [ -n "$app_pid" ]; then
  kill -SEGV "$app_pid"
  wait_for crash "EXIT=139" 5 && ok "SIGSEGV: exit 139" || fail "SIGSEGV did not end with 139"
  wait_for crash "terminal restored" 2 || fail "no crash message"
  [ "$(tm crash display -p -t crash '#{alternate_on}')" = 0 ] && ok "alternate screen off after SIGSEGV" || fail "alternate screen on after SIGSEGV"
  show crash "after SIGSEGV"
else
  fail "could not find the explore process"
fi

# ---- 5. compare mode: two laws side by side, keys for both, recording, compact and too small -----------
for bad in "crc" "crc,vdrc,bizon,mcnamara-falcon,random" "crc,vdcr" "crc,crc" "crc,random" "crc,random:auto"; do
  "$BIN" explore --compare "$bad" </dev/null >/dev/null 2>"$WORK/err"; rc=$?
  echo "explore --compare $bad: rc=$rc: $(head -1 "$WORK/err")"
  [ $rc -eq 2 ] || fail "explore --compare $bad exited $rc, want 2"
  [ "$(wc -l <"$WORK/err")" -eq 1 ] || fail "explore --compare $bad: not one line"
  grep -q "2 to 4\|allowed\|--r-pdf\|vdrc in the list\|twice" "$WORK/err" || fail "explore --compare $bad: does not say what is allowed"
done
new_shell cmp xterm-256color
tm cmp resize-window -t cmp -x 140 -y 40
run_in cmp "\"$BIN\" explore --compare crc,vdrc --g-scale 1e-4 --speed 0 --out $WORK/cmp-out"
wait_for cmp "ratios to crc" 10 && ok "compare screen appears" || fail "compare screen did not appear"
wait_for cmp "vdrc/crc" 10 || true
# Both laws, and two values of λ (one per law) in the running-values header.
wait_for cmp "λ: crc" 10 || fail "no running λ header"
screen=$(cap cmp)
grep -q "vdrc" <<<"$screen" && grep -q "crc" <<<"$screen" || fail "both laws not on screen"
grep -Eq "λ: crc [0-9.]+±[0-9.e+-]+  vdrc [0-9.]+±" <<<"$screen" && ok "two λ on screen" || fail "two λ not on screen"
show cmp "compare crc,vdrc"
tm cmp send-keys -t cmp ']'
wait_for cmp "Gamma -> 11.00" 5 && ok "] changes Γ" || fail "] did not change Γ"
wait_for cmp "Γ=11.00" 3 || fail "status line Γ"
wait_for cmp "every column" 3 && ok "statistics restarted for every column" || fail "not every column restarted"
tm cmp send-keys -t cmp 'R'
wait_for cmp "REC" 5 && ok "R starts recording" || fail "R did not record"
sleep 1
tm cmp send-keys -t cmp 'R'
wait_for cmp "recording stopped" 5 || fail "second R did not stop"
pngs=$(ls "$WORK"/cmp-out/rec-001/frame_*.png 2>/dev/null | wc -l)
[ "$pngs" -ge 2 ] && ok "R twice recorded $pngs PNGs" || fail "R twice recorded $pngs PNGs (want >= 2)"
end=$(( $(now_ms) + 30000 * WAIT_SCALE / 6 ))
while [ ! -f "$WORK/cmp-out/rec-001/manifest.json" ] && (( $(now_ms) < end )); do sleep 0.1; done
python3 -c "import json,sys; m=json.load(open(sys.argv[1])); assert m['compare']==['crc','vdrc'] and m['count']>=2, m" \
  "$WORK/cmp-out/rec-001/manifest.json" && ok "recording manifest names both laws" || fail "recording manifest"
show cmp "after recording"
resized cmp 80x24 "compact layout" 5 "compact layout"
resized cmp 40x10 "terminal too small" 5 "too-small notice"
tm cmp send-keys -t cmp 'q'
wait_for cmp "EXIT=0" 10 && ok "compare: q exits 0" || fail "compare: q did not exit 0"

echo "tui_explore: $fails failure(s)"
[ $fails -eq 0 ]
