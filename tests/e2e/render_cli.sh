#!/usr/bin/env bash
# e2e: `microbed render frames|spacetime`, their errors, and the headless main job.
#   $1 = path of the microbed binary, $2 = source dir
set -uo pipefail
BIN=${1:?usage: render_cli.sh MICROBED_BIN SRC_DIR}
T=$(mktemp -d "${TMPDIR:-/tmp}/microbed-e2e-render.XXXXXX")
trap 'rm -rf "$T"' EXIT
# Under the sanitize preset, Mesa/llvmpipe's process-lifetime allocations would make LeakSanitizer fail
# every command at exit; suppress those libraries only (no effect on a normal build).
printf 'leak:libLLVM\nleak:libgallium\nleak:libOSMesa\nleak:libglapi\nleak:swrast_dri\nleak:libfreetype\n' >"$T/lsan.supp"
export LSAN_OPTIONS="suppressions=$T/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
fail=0
ok()   { echo "ok   $*"; }
bad()  { echo "FAIL $*"; fail=1; }
is_png() { [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = "89504e470d0a1a0a" ]; }
FAST=(--warmup 200 --seed 7)

# --- frames
if "$BIN" render frames "${FAST[@]}" --frames 5 --every 0.25 --size 320x240 --out "$T/f" >"$T/out" 2>"$T/err"; then
  ok "render frames exits 0"
else
  bad "render frames failed: $(cat "$T/err")"
fi
n=$(ls "$T/f"/frame_*.png 2>/dev/null | wc -l)
[ "$n" -eq 5 ] && ok "5 frames written" || bad "expected 5 frames, found $n"
for f in "$T/f"/frame_00000{0,4}.png; do is_png "$f" && ok "$f is a PNG" || bad "$f is not a PNG"; done
python3 - "$T/f/manifest.json" <<'PY' && ok "manifest.json lists the frames" || bad "manifest.json wrong"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["count"] == 5 and len(m["frames"]) == 5, m
assert m["frames"][0]["file"] == "frame_000000.png"
assert m["size"] == [320, 240] and m["params"]["seed"] == 7
t = [f["t_cycles"] for f in m["frames"]]
assert all(abs((b - a) - 0.25) < 1e-9 for a, b in zip(t, t[1:])), t
PY
ls -A "$T/f" | grep -q '\.tmp' && bad "temporary files left in the frame folder" || ok "no temporary files left"
grep -aq "microbed.params" "$T/f/frame_000000.png" && ok "frames carry the parameters (tEXt)" || bad "no microbed.params chunk"

# Same seed, same frames (deterministic simulation and drawing).
"$BIN" render frames "${FAST[@]}" --frames 2 --every 0.25 --size 320x240 --out "$T/f2" >/dev/null 2>&1
cmp -s "$T/f/frame_000001.png" "$T/f2/frame_000001.png" && ok "same seed, same frame" || bad "frames differ between identical runs"

# --- spacetime (its --cycles is the window)
if "$BIN" render spacetime "${FAST[@]}" --cycles 3 --size 400x300 --out "$T/st.png" --colour velocity >"$T/out" 2>"$T/err"; then
  is_png "$T/st.png" && ok "render spacetime writes a PNG" || bad "spacetime output is not a PNG"
  grep -q "3 cycles" "$T/out" && ok "spacetime window is --cycles" || bad "spacetime did not report 3 cycles: $(cat "$T/out")"
else
  bad "render spacetime failed: $(cat "$T/err")"
fi
"$BIN" render spacetime "${FAST[@]}" --cycles 2 --log --size 400x300 --out "$T/stlog.png" >/dev/null 2>&1 \
  && ok "log space-time" || bad "log space-time failed"

# --- comparisons: side-by-side frames, stacked space-time panels
if "$BIN" render frames "${FAST[@]}" --compare crc,vdrc --frames 3 --every 0.25 --size 640x240 --out "$T/c" >"$T/out" 2>"$T/err"; then
  ok "render frames --compare exits 0"
else
  bad "render frames --compare failed: $(cat "$T/err")"
fi
python3 - "$T/c/manifest.json" <<'PY' && ok "compare manifest: laws in order, one λ per law, one clock" || bad "compare manifest wrong"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["compare"] == ["crc", "vdrc"], m["compare"]
assert m["count"] == 3 and m["size"] == [640, 240]
assert m["params_by_law"]["crc"]["law"] == "crc" and m["params_by_law"]["vdrc"]["law"] == "vdrc"
assert m["params_by_law"]["crc"]["seed"] == m["params_by_law"]["vdrc"]["seed"] == 7
t = [f["t_cycles"] for f in m["frames"]]
assert all(abs((b - a) - 0.25) < 1e-9 for a, b in zip(t, t[1:])), t
assert set(m["frames"][-1]["lambda"]) == {"crc", "vdrc"}, m["frames"][-1]
PY
grep -aq "microbed.compare" "$T/c/frame_000000.png" && grep -aq "microbed.params.vdrc" "$T/c/frame_000000.png" \
  && ok "compare frames name every law (tEXt)" || bad "compare frame chunks"
if "$BIN" render spacetime "${FAST[@]}" --compare vdrc,crc,bizon --cycles 2 --out "$T/cst.png" >"$T/out" 2>"$T/err"; then
  grep -q "laws vdrc,crc,bizon" "$T/out" && ok "render spacetime --compare: $(cat "$T/out")" || bad "spacetime --compare said: $(cat "$T/out")"
  python3 - "$T/cst.png" <<'PY' && ok "stacked space-time: 1280x1080, chunks per law" || bad "stacked space-time PNG"
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
w, h = struct.unpack(">II", data[16:24])
assert (w, h) == (1280, 1080), (w, h)
assert b"microbed.compare\x00vdrc,crc,bizon" in data
for law in (b"vdrc", b"crc", b"bizon"):
    assert b"microbed.params." + law + b"\x00" in data, law
PY
else
  bad "render spacetime --compare failed: $(cat "$T/err")"
fi
expect_usage() {  # name, expected text, command...
  local name=$1 text=$2; shift 2
  "$@" >"$T/out" 2>"$T/err"
  local rc=$?
  local lines; lines=$(wc -l <"$T/err")
  if [ $rc -eq 2 ] && [ "$lines" -eq 1 ] && grep -qF -- "$text" "$T/err"; then ok "$name: exit 2, '$(cat "$T/err")'"
  else bad "$name: rc=$rc, stderr: $(cat "$T/err")"; fi
}
expect_usage "--compare one law" "give 2 to 4" "$BIN" render frames --compare crc --out "$T/x1"
expect_usage "--compare five laws" "5 laws" "$BIN" render frames --compare crc,vdrc,bizon,mcnamara-falcon,random --out "$T/x2"
expect_usage "--compare unknown" "unknown law 'foo'" "$BIN" render spacetime --compare crc,foo --out "$T/x3.png"
expect_usage "--compare duplicate" "twice" "$BIN" render frames --compare vdrc,vdrc --out "$T/x4"
expect_usage "--compare random without PDF" "--r-pdf" "$BIN" render frames --compare crc,random --out "$T/x5"
expect_usage "--compare random:auto headless" "live only" "$BIN" render frames --compare vdrc,random:auto --out "$T/x6"
expect_usage "--compare too narrow" "too narrow" "$BIN" render frames --compare crc,vdrc,bizon --size 150x100 --out "$T/x7"
for x in x1 x2 x3.png x4 x5 x6 x7; do [ -e "$T/$x" ] && bad "bad --compare wrote $x"; done

# --- errors: exit 2, one line on stderr naming the value, no files
expect_usage "size 0x10" "'0x10'" "$BIN" render frames --frames 1 --size 0x10 --out "$T/e1"
[ -e "$T/e1" ] && bad "bad size created the output folder" || ok "bad size: nothing written"
expect_usage "size foo" "'foo'" "$BIN" render spacetime --size foo --out "$T/e2.png"
[ -e "$T/e2.png" ] && bad "bad size wrote a file" || ok "bad size: no file"
touch "$T/plain"
expect_usage "unwritable --out" "$T/plain/sub" "$BIN" render frames "${FAST[@]}" --frames 1 --size 320x240 --out "$T/plain/sub"
expect_usage "missing folder" "does not exist" "$BIN" render spacetime "${FAST[@]}" --cycles 1 --out "$T/nope/st.png"
expect_usage "scale" "allowed: follow, linear, log" "$BIN" render frames --scale sideways --out "$T/e3"
expect_usage "cycles on frames" "--cycles" "$BIN" render frames --cycles 5 --out "$T/e4"
expect_usage "bad run option" "--gamma" "$BIN" render spacetime --gamma abc --out "$T/e5.png"
expect_usage "unknown subcommand" "allowed: frames, spacetime" "$BIN" render movie

# --- --mp4: a video through ffmpeg (scripts/setup installs it); without ffmpeg on PATH, exit 2 before rendering
expect_usage "--mp4 without ffmpeg" "ffmpeg is not on PATH" env PATH=/nonexistent "$BIN" render frames "${FAST[@]}" --frames 2 \
  --size 320x240 --out "$T/nm" --mp4 "$T/nm.mp4"
[ ! -e "$T/nm" ] && [ ! -e "$T/nm.mp4" ] && ok "--mp4 without ffmpeg: nothing written" || bad "--mp4 without ffmpeg wrote files"
if command -v ffmpeg >/dev/null 2>&1; then
  "$BIN" render frames "${FAST[@]}" --frames 4 --size 320x240 --out "$T/m" --mp4 "$T/m.mp4" >/dev/null 2>&1
  [ -s "$T/m.mp4" ] && ok "--mp4 made a video" || bad "--mp4 made no video"
else
  bad "ffmpeg not installed (scripts/setup installs it)"
fi

# --- the headless main job (stdout is not a terminal here)
if MICROBED_OUT="$T/h" "$BIN" </dev/null >"$T/out" 2>"$T/err"; then
  grep -q "$T/h" "$T/out" && ok "headless job says where" || bad "headless job did not name its folder: $(cat "$T/out")"
  [ -e "$T/h/spacetime.png" ] && [ -e "$T/h/frames/manifest.json" ] && [ -e "$T/h/frames/frame_000000.png" ] \
    && ok "headless job wrote frames and a space-time plot" || bad "headless job output missing: $(ls -R "$T/h")"
  [ -e "$T/h/compare/spacetime.png" ] && [ -e "$T/h/compare/frames/frame_000039.png" ] \
    && python3 -c "import json,sys; m=json.load(open(sys.argv[1])); assert m['compare']==['vdrc','crc'] and m['params']['g_scale']==1e-4 and m['params']['gamma']==10" "$T/h/compare/frames/manifest.json" \
    && ok "headless job wrote the comparison VDRC | CRC at 1e-4 g, Γ = 10" || bad "headless comparison missing: $(ls -R "$T/h/compare" 2>&1 | head)"
  # ... and prints its numbers: each law's λ, Z̄, τ_D f and their ratios, the last frame's λ in the manifest.
  python3 - "$T/out" "$T/h/compare/frames/manifest.json" <<'PY' && ok "headless job prints VDRC's and CRC's λ, Z̄, τ_D f and the ratios" || bad "headless job's comparison numbers: $(cat "$T/out")"
import json, re, sys
out = open(sys.argv[1]).read()
lam = json.load(open(sys.argv[2]))["frames"][-1]["lambda"]
rows = {m.group(1): float(m.group(2)) for m in re.finditer(r"^  (vdrc|crc) +([-\d.e+]+)", out, re.M)}
assert set(rows) == {"vdrc", "crc"}, out
for law in rows: assert abs(rows[law] - lam[law]) <= 5e-4 * abs(lam[law]), (law, rows[law], lam[law])  # %.4g printed
ratio = float(re.search(r"vdrc/crc: λ ([-\d.e+]+)", out).group(1))
assert abs(ratio - lam["vdrc"] / lam["crc"]) <= 5e-3 * ratio, (ratio, lam)  # %.3g printed
assert "Z̄" in out and "τ_D f" in out
PY
else
  bad "headless job failed: $(cat "$T/err")"
fi
MICROBED_OUT="$T/plain/x" "$BIN" </dev/null >/dev/null 2>"$T/err"; rc=$?
[ $rc -eq 2 ] && ok "headless job with an unwritable folder: exit 2" || bad "headless unwritable: rc=$rc $(cat "$T/err")"

exit $fail
