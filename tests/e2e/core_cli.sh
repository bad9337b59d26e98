#!/usr/bin/env bash
# microbed run: bad input -> one line on stderr naming the value, exit 2, no files; good input -> the
# JSON contract and the --out files. Usage: core_cli.sh MICROBED SOURCE_DIR
set -u
bin="$1"; src="$2"
tmp=$(mktemp -d); trap 'chmod -R u+w "$tmp"; rm -rf "$tmp"' EXIT
fail=0
skipped=""  # checks that cannot run here: reported with SKIP, and the script exits 77 unless something failed
runner=command  # bad() runs the binary through this (readonly_run for the read-only folder)
bad() {  # bad EXPECTED_TEXT ARGS...: exit 2, one stderr line containing EXPECTED_TEXT, nothing on stdout
  local want="$1"; shift
  local out err rc
  out=$($runner "$bin" run --quiet "$@" 2>"$tmp/err"); rc=$?
  err=$(cat "$tmp/err")
  local lines; lines=$(printf '%s' "$err" | grep -c '')
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ] || ! grep -qF -- "$want" "$tmp/err" || [ -n "$out" ]; then
    echo "FAIL: run $* -> rc=$rc lines=$lines stderr='$err' stdout='$out' (want '$want')"; fail=1
  fi
}
bad "--n 0" --n 0
bad "--n -3" --n -3
bad "--n '1.5'" --n 1.5
bad "--gamma 0" --gamma 0
bad "--gamma 'nan'" --gamma nan
bad "--gamma 'inf'" --gamma inf
bad "--gamma 'abc'" --gamma abc
bad "--law 'foo'" --law foo
bad "--r 1.5" --law crc --r 1.5
bad "--eps 0" --eps 0
bad "--cycles 0" --cycles 0
bad "--g-scale" --g-scale -1
bad "--tc" --tc -1
bad "--samples-per-cycle" --samples-per-cycle 0
bad "--seed" --seed -5
bad "--contact" --contact sticky
bad "needs --r-pdf" --law random
bad "--r-pdf $tmp/missing.csv" --law random --r-pdf "$tmp/missing.csv"
bad "--bogus" --bogus 3
bad "--preset 'nope'" --preset nope
printf 'gamma = [1, 2\n' > "$tmp/broken.toml"
bad "malformed TOML" --config "$tmp/broken.toml"
printf 'gama = 3\n' > "$tmp/typo.toml"
bad "unknown key 'gama'" --config "$tmp/typo.toml"
printf 'gamma = 0\n' > "$tmp/zero.toml"
bad "--gamma 0" --config "$tmp/zero.toml"
# A folder the binary cannot write into, as root too (tests/e2e/lib/readonly.sh).
. "$src/tests/e2e/lib/readonly.sh"
mkdir "$tmp/ro"
if readonly_setup "$tmp/ro" "$bin"; then
  echo "read-only folder: $READONLY_HOW"
  runner=readonly_run
  bad "--out $tmp/ro/x" --out "$tmp/ro/x" --cycles 1 --warmup 1
  runner=command
else
  echo "SKIP: --out into a read-only folder: $READONLY_WHY"; skipped="--out into a read-only folder"
fi
touch "$tmp/afile"
bad "--out $tmp/afile/sub" --out "$tmp/afile/sub" --cycles 1 --warmup 1
# Mistakes a newcomer makes, on every command: one line in microbed's style naming the closest valid
# names (edit distance over the option table, the commands and the laws), exit 2.
abs_bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
bad_cmd() {  # bad_cmd EXPECTED_TEXT COMMAND ARGS...: exit 2, exactly one stderr line containing it
  local want="$1"; shift
  local out err rc lines
  out=$(cd "$tmp" && "$abs_bin" "$@" 2>"$tmp/err" </dev/null); rc=$?
  err=$(cat "$tmp/err")
  lines=$(printf '%s' "$err" | grep -c '')
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ] || ! grep -qF -- "$want" "$tmp/err"; then
    echo "FAIL: $* -> rc=$rc lines=$lines stderr='$err' (want '$want')"; fail=1
  fi
}
bad_cmd "microbed run: unknown option '--gama' (did you mean --gamma?)" run --gama 5
bad_cmd "microbed run: unknown option '--Gamma' (did you mean --gamma?)" run --Gamma 5
bad_cmd "microbed run: unknown option '--gscale' (did you mean --g-scale?)" run --gscale 1e-2
bad_cmd "microbed run: unknown option '-n' (did you mean --n?)" run -n 5
bad_cmd "microbed run: unknown option '--gama' (did you mean --gamma?)" run --gama=5
bad_cmd "microbed run: unexpected argument '5'" run 5
bad_cmd "microbed run: option --gamma given 2 times; give it once" run --gamma 5 --gamma 6
bad_cmd "microbed run: option --gamma needs a value" run --gamma
bad_cmd "--law 'VDRX': allowed: crc, vdrc, bizon, mcnamara-falcon, random, table (did you mean vdrc?)" run --law VDRX
bad_cmd "--law 'bizzon': allowed: crc, vdrc, bizon, mcnamara-falcon, random, table (did you mean bizon?)" run --law bizzon
bad_cmd "--law 'foo': allowed: crc, vdrc, bizon, mcnamara-falcon, random" run --law foo
bad_cmd "microbed: unknown command 'rnu' (did you mean run?); allowed:" rnu
bad_cmd "microbed: unknown command 'figure' (did you mean figures?)" figure
bad_cmd "microbed sweep: unknown option '--gama' (did you mean --gamma?)" sweep --gama 5
bad_cmd "microbed map: unknown option '--gamas' (did you mean --gammas?)" map --gamas 5 --out m
bad_cmd "microbed figures: option --out is required: output folder" figures
bad_cmd "microbed merge: missing DIR...: sweep folders" merge
bad_cmd "microbed bench: unknown option '--secs'" bench --secs 1
bad_cmd "microbed explore: unknown option '--gama' (did you mean --gamma?)" explore --gama 5
bad_cmd "unknown law 'VDRCC'; allowed: crc, vdrc, bizon, mcnamara-falcon, random, table, random:auto (did you mean vdrc?)" explore --compare crc,VDRCC
if "$bin" render --help >/dev/null 2>&1; then  # built with the renderer
  bad_cmd "microbed render frames: unknown option '--frame' (did you mean --frames?)" render frames --frame 30
  bad_cmd "microbed render: missing subcommand; allowed: frames, spacetime" render
  bad_cmd "microbed render: unknown subcommand 'frame' (did you mean frames?)" render frame
  bad_cmd "--cycles has no meaning for render frames" render frames --cycles 3
  "$bin" render frames --help | grep -q -- "--cycles" && { echo "FAIL: render frames --help lists --cycles, which it refuses"; fail=1; }
  "$bin" render frames --help | grep -q -- "--frames" || { echo "FAIL: render frames --help lacks --frames"; fail=1; }
fi
# Nothing was written by the failures.
if [ -n "$(find "$tmp" -name '*.json' -o -name '*.csv' -o -name '*.npy' | grep -v -e broken -e typo -e zero)" ]; then
  echo "FAIL: files written by failing runs"; fail=1
fi

# Law names in any case: --law VDRC runs vdrc (the same numbers as --law vdrc).
lc=$("$bin" run --law vdrc --cycles 2 --warmup 50 --json --quiet | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["params"]["law"], d["lambda"])')
uc=$("$bin" run --law VDRC --cycles 2 --warmup 50 --json --quiet | python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["params"]["law"], d["lambda"])')
[ "$lc" = "$uc" ] && [ "${lc%% *}" = vdrc ] || { echo "FAIL: --law VDRC gave '$uc', --law vdrc '$lc'"; fail=1; }
# sweep without a LIST is one point, and says so.
"$bin" sweep --cycles 1 --warmup 20 >"$tmp/one.csv" 2>"$tmp/one.err" || { echo "FAIL: sweep without a grid"; fail=1; }
[ "$(grep -c '' "$tmp/one.csv")" -eq 2 ] || { echo "FAIL: sweep without a grid: not one row"; fail=1; }
grep -q "no grid axis.*one point" "$tmp/one.err" || { echo "FAIL: sweep without a grid does not say it is one point: $(cat "$tmp/one.err")"; fail=1; }

# A warning that every point of a sweep gives (short runs: error bars too small) is printed once, then counted.
"$bin" sweep --seed 1,2,3 --cycles 20 --warmup 100 -j 1 >/dev/null 2>"$tmp/sw.err" || { echo "FAIL: sweep of 3 seeds"; fail=1; }
[ "$(grep -c 'warning at point [0-9]*:' "$tmp/sw.err")" -eq 1 ] || { echo "FAIL: a repeated warning printed more than once: $(cat "$tmp/sw.err")"; fail=1; }
grep -q "the warning at point 0 came at 3 points in all" "$tmp/sw.err" || { echo "FAIL: no count of the repeated warning: $(cat "$tmp/sw.err")"; fail=1; }

# A good run: exactly one JSON object with the contract keys; the config file and the command line merge.
printf 'n = 4\ngamma = 12.5\nlaw = "bizon"\n' > "$tmp/cfg.toml"
"$bin" run --config "$tmp/cfg.toml" --gamma 11 --cycles 20 --warmup 100 --json --quiet --out "$tmp/out" >"$tmp/j.json" 2>"$tmp/err" || { echo "FAIL: good run"; cat "$tmp/err"; fail=1; }
python3 - "$tmp/j.json" "$tmp/out" <<'PY' || fail=1
import json, sys, os, struct
txt = open(sys.argv[1]).read()
j = json.loads(txt)
assert txt.strip().count('\n') == 0, "more than one line of JSON"
keys = "lambda zbar zcm_d tau_d_f tau_d_f_err mean_energy mean_energy_err power_in power_diss power_diss_err tau_d_f_err_energy_only energy_diss_batch_correlation v_out_of_range_fraction v_min v_max mean_r mean_r_pair mean_r_plate collisions pair_collisions plate_collisions tc_elastic merges contact_time_fraction resting_events samples sim_time_s wall_s collisions_per_s".split()
missing = [k for k in keys if k not in j]
assert not missing, f"missing keys {missing}"
p = j["params"]
assert p["n"] == 4 and p["gamma"] == 11 and p["law"] == "bizon", p
for k in ("omega", "f", "v_c"): assert k in p, k
assert abs(p["v_pdf_range"] - 10 * p["a0_omega"]) < 1e-12 * p["v_pdf_range"], p["v_pdf_range"]  # automatic ±10 A0ω
assert j["v_min"] >= -p["v_pdf_range"] and j["v_max"] <= p["v_pdf_range"] and j["v_out_of_range_fraction"] == 0, j
for k in ("tau_d_f_err", "mean_energy_err", "power_diss_err"): assert j[k] > 0, (k, j[k])
assert j["samples"] == 200, j["samples"]
d = sys.argv[2]
for f in ("summary.json", "pdf_r.csv", "pdf_v.csv", "series.csv", "r_sequence.npy"):
    assert os.path.isfile(os.path.join(d, f)), f
assert not [f for f in os.listdir(d) if ".tmp." in f], "temporary files left"
raw = open(os.path.join(d, "r_sequence.npy"), "rb").read()
assert raw[:6] == b"\x93NUMPY"
hl = struct.unpack("<H", raw[8:10])[0]
n = (len(raw) - 10 - hl) // 8
s = json.load(open(os.path.join(d, "summary.json")))
assert n == s["r_sequence_length"] and n > 0, (n, s["r_sequence_length"])
vals = struct.unpack(f"<{n}d", raw[10+hl:])
assert all(0 <= v <= 1 for v in vals)
hdr = open(os.path.join(d, "pdf_r.csv")).readline().strip().split(",")
assert hdr[:3] == ["r_lo", "r_hi", "r"] and "density_all" in hdr, hdr
rows = open(os.path.join(d, "series.csv")).read().strip().split("\n")
assert len(rows) == 201, len(rows)
PY
# --help lists every option with its default; --version answers.
"$bin" run --help | grep -q -- "--g-scale" || { echo "FAIL: run --help"; fail=1; }
"$bin" --version | grep -q "microbed" || { echo "FAIL: --version"; fail=1; }
# Same seed => same JSON observables.
a=$("$bin" run --cycles 30 --warmup 200 --json --quiet | python3 -c 'import json,sys; d=json.load(sys.stdin); d.pop("wall_s"); d.pop("collisions_per_s"); print(json.dumps(d, sort_keys=True))')
b=$("$bin" run --cycles 30 --warmup 200 --json --quiet | python3 -c 'import json,sys; d=json.load(sys.stdin); d.pop("wall_s"); d.pop("collisions_per_s"); print(json.dumps(d, sort_keys=True))')
[ "$a" = "$b" ] || { echo "FAIL: same seed, different JSON"; fail=1; }
# The hard regime finishes and reports the contact model's share with a warning.
"$bin" run --n 50 --gamma 1.5 --g-scale 1e-4 --law vdrc --cycles 200 --warmup 300 --json --quiet >"$tmp/h.json" 2>"$tmp/herr" || { echo "FAIL: hard regime"; fail=1; }
grep -q "warning" "$tmp/herr" || { echo "FAIL: no warning in the hard regime"; fail=1; }
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert "contact_time_fraction" in d and d["tc_elastic"] > 0' "$tmp/h.json" || fail=1
# microbed bench --json: the bench contract (one JSON object, a `cases` list with these keys), and
# --repeat's segments (their collisions add up to the case's, each rate positive, median inside the range).
"$bin" bench --json --case n30 --seconds 0.05 --repeat 3 >"$tmp/b.json" 2>"$tmp/berr" || { echo "FAIL: bench --json"; cat "$tmp/berr"; fail=1; }
python3 - "$tmp/b.json" <<'PY' || fail=1
import json, sys
txt = open(sys.argv[1]).read()
assert txt.strip().count("\n") == 0, "more than one line of JSON"
cases = json.loads(txt)["cases"]
assert [c["name"] for c in cases] == ["n30"], [c["name"] for c in cases]
c = cases[0]
for k in "name n law gamma g_scale collisions wall_s collisions_per_s segments segment_collisions_per_s collisions_per_s_median collisions_per_s_min collisions_per_s_max".split():
    assert k in c, k
assert c["n"] == 30 and c["law"] == "vdrc" and c["gamma"] == 50 and c["g_scale"] == 1e-4, c
assert c["segments"] == 3 and len(c["segment_collisions_per_s"]) == 3, c
assert all(r > 0 for r in c["segment_collisions_per_s"]), c
assert c["collisions_per_s_min"] <= c["collisions_per_s_median"] <= c["collisions_per_s_max"], c
assert c["wall_s"] >= 3 * 0.05 and c["collisions"] > 0, c
assert abs(c["collisions_per_s"] - c["collisions"] / c["wall_s"]) <= 1e-9 * c["collisions_per_s"], c
PY
"$bin" bench --case crc --seconds 0.05 --repeat 2 >"$tmp/b.txt" || { echo "FAIL: bench table"; fail=1; }
grep -q "median" "$tmp/b.txt" && grep -q "^crc-g " "$tmp/b.txt" || { echo "FAIL: bench table with --repeat"; cat "$tmp/b.txt"; fail=1; }
[ $fail -ne 0 ] && exit 1
if [ -n "$skipped" ]; then echo "SKIP: core_cli: everything else passed; not run here: $skipped"; exit 77; fi
echo "core_cli: all passed"
exit 0
