#!/usr/bin/env bash
# The measured law end to end: every bad table (and --law table without --r-table) exits 2 with one stderr
# line naming the file and the row; a good table runs, its JSON params carry the path, the rows and the
# hash of the file's bytes; it works as a sweep's law axis, in map --laws, through a checkpoint, and every
# law of the table is listed by run --help. Usage: law_table.sh MICROBED SOURCE_DIR
set -u
bin="$1"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
bad() {  # bad EXPECTED_TEXT ARGS...: exit 2, one stderr line containing EXPECTED_TEXT, nothing on stdout
  local want="$1"; shift
  local out err rc
  out=$("$bin" run --quiet --cycles 5 --warmup 100 "$@" 2>"$tmp/err"); rc=$?
  err=$(cat "$tmp/err")
  local lines; lines=$(printf '%s' "$err" | grep -c '')
  if [ "$rc" -ne 2 ] || [ "$lines" -ne 1 ] || ! grep -qF -- "$want" "$tmp/err" || [ -n "$out" ]; then
    echo "FAIL: run $* -> rc=$rc lines=$lines stderr='$err' stdout='$out' (want '$want')"; fail=1
  fi
}
table() {  # table NAME LINES...: a CSV file in $tmp
  local f="$tmp/$1"; shift
  printf '%s\n' "$@" > "$f"
  echo "$f"
}
bad "--law table needs --r-table" --law table
bad "--r-table $tmp/missing.csv: not a readable file" --law table --r-table "$tmp/missing.csv"
bad "--r-table $tmp: not a readable file" --law table --r-table "$tmp"
f=$(table noheader.csv "0.1,0.9" "0.5,0.6"); bad "$f: line 1: '0.1,0.9' is not the header v,r" --law table --r-table "$f"
f=$(table empty.csv); bad "$f: empty" --law table --r-table "$f"
f=$(table onerow.csv "v,r" "0.1,0.9"); bad "$f: 1 row; a table of r(v) needs at least two rows" --law table --r-table "$f"
f=$(table norow.csv "v,r"); bad "$f: 0 rows" --law table --r-table "$f"
f=$(table unsorted.csv "v,r" "0.1,0.9" "0.5,0.8" "0.3,0.7"); bad "$f: row 3 (line 4): v = 0.3 is not above the previous row's 0.5" --law table --r-table "$f"
f=$(table repeated.csv "v,r" "0.1,0.9" "0.1,0.8"); bad "$f: row 2 (line 3): v = 0.1 is not above the previous row's 0.1" --law table --r-table "$f"
f=$(table rhigh.csv "v,r" "0.1,0.9" "0.5,1.2"); bad "$f: row 2 (line 3): r = 1.2 is outside [0, 1]" --law table --r-table "$f"
f=$(table rneg.csv "v,r" "0.1,-0.1" "0.5,0.5"); bad "$f: row 1 (line 2): r = -0.1 is outside [0, 1]" --law table --r-table "$f"
f=$(table nan.csv "v,r" "0.1,0.9" "0.5,nan"); bad "$f: row 2 (line 3): r = nan is not a finite number" --law table --r-table "$f"
f=$(table vnan.csv "v,r" "NaN,0.9" "0.5,0.5"); bad "$f: row 1 (line 2): v = NaN is not a finite number" --law table --r-table "$f"
f=$(table text.csv "v,r" "0.1,0.9" "fast,0.5"); bad "$f: row 2 (line 3): v 'fast' is not a number" --law table --r-table "$f"
f=$(table three.csv "v,r" "0.1,0.9,1" "0.5,0.5"); bad "$f: row 1 (line 2): '0.1,0.9,1' is not two values v,r" --law table --r-table "$f"
f=$(table vneg.csv "v,r" "-0.1,0.9" "0.5,0.5"); bad "$f: row 1 (line 2): v = -0.1: a speed must be >= 0" --law table --r-table "$f"
f=$(table blankcell.csv "v,r" "0.1," "0.5,0.5"); bad "$f: row 1 (line 2): r '' is not a number" --law table --r-table "$f"
if [ "$(id -u)" -ne 0 ]; then
  f=$(table unreadable.csv "v,r" "0.1,0.9" "0.5,0.5"); chmod 000 "$f"
  bad "$f: cannot read the file" --law table --r-table "$f"
fi

# A good table: a comment, CRLF line ends, spaces around the cells.
good="$tmp/good.csv"
printf '# drop test, steel on steel\r\nv, r\r\n0.001, 0.99\r\n0.01,0.97\r\n0.1 ,0.93\r\n1,0.85\r\n' > "$good"
if ! "$bin" run --quiet --law table --r-table "$good" --cycles 20 --warmup 300 --json > "$tmp/good.json" 2>"$tmp/err"; then
  echo "FAIL: a good table did not run: $(cat "$tmp/err")"; fail=1
fi
python3 - "$tmp/good.json" "$good" <<'EOF' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
p = j["params"]
h = 1469598103934665603
for b in open(sys.argv[2], "rb").read():
    h = ((h ^ b) * 1099511628211) % 2**64
ok = p["law"] == "table" and p["r_table"] == sys.argv[2] and p["r_table_rows"] == 4 \
    and p["r_table_hash"] == f"{h:016x}" and j["collisions"] > 0
if not ok:
    print("FAIL: JSON params of a table run:", {k: p.get(k) for k in ("law", "r_table", "r_table_rows", "r_table_hash")}, f"{h:016x}")
    sys.exit(1)
EOF
# Another file, another hash; the same bytes elsewhere, the same hash.
cp "$good" "$tmp/copy.csv"
"$bin" run --quiet --law table --r-table "$tmp/copy.csv" --cycles 20 --warmup 300 --json > "$tmp/copy.json" 2>/dev/null
printf 'v,r\n0.001,0.99\n1,0.85\n' > "$tmp/other.csv"
"$bin" run --quiet --law table --r-table "$tmp/other.csv" --cycles 20 --warmup 300 --json > "$tmp/other.json" 2>/dev/null
python3 - "$tmp/good.json" "$tmp/copy.json" "$tmp/other.json" <<'EOF' || fail=1
import json, sys
a, b, c = (json.load(open(f))["params"]["r_table_hash"] for f in sys.argv[1:4])
if a != b or a == c:
    print("FAIL: hashes good/copy/other:", a, b, c); sys.exit(1)
EOF

# --help lists every law; a checkpoint resumes the table run.
help=$("$bin" run --help)
for law in crc vdrc bizon mcnamara-falcon random table; do
  case "$help" in *"$law ("*) ;; *) echo "FAIL: run --help does not list law $law"; fail=1 ;; esac
done
"$bin" run --quiet --law table --r-table "$good" --cycles 10 --warmup 300 --save-state "$tmp/s.ckpt" --json > "$tmp/a.json" 2>/dev/null
rm "$good"  # the checkpoint holds the rows: the file is no longer needed
if ! "$bin" run --quiet --resume "$tmp/s.ckpt" --cycles 20 --json > "$tmp/b.json" 2>"$tmp/err"; then
  echo "FAIL: resuming a table run: $(cat "$tmp/err")"; fail=1
fi
python3 - "$tmp/b.json" <<'EOF' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
if j["params"]["law"] != "table" or j["params"]["r_table_rows"] != 4:
    print("FAIL: resumed table run:", j["params"].get("law"), j["params"].get("r_table_rows")); sys.exit(1)
EOF
cp "$tmp/copy.csv" "$good"

# A sweep with a law axis of vdrc and table; a map with --laws crc,table.
if ! "$bin" sweep --law vdrc,table --r-table "$good" --gamma 10 --cycles 20 --warmup 300 -q > "$tmp/sweep.csv" 2>"$tmp/err"; then
  echo "FAIL: sweep --law vdrc,table: $(cat "$tmp/err")"; fail=1
fi
if [ "$(grep -c ',table,\|^table,\|,table$' "$tmp/sweep.csv")" -lt 1 ] || [ "$(grep -c '' "$tmp/sweep.csv")" -ne 3 ]; then
  echo "FAIL: sweep table: $(cat "$tmp/sweep.csv")"; fail=1
fi
if ! "$bin" map --laws crc,table --r-table "$good" --gammas 10 --g-scales 1e-4 --seeds 1 --cycles 20 --warmup 300 \
    --out "$tmp/map" -j 1 -q > /dev/null 2>"$tmp/err"; then
  echo "FAIL: map --laws crc,table: $(cat "$tmp/err")"; fail=1
fi
out=$("$bin" map --laws crc,random --gammas 10 --g-scales 1e-4 --seeds 1 --out "$tmp/map2" -q 2>&1); rc=$?
if [ "$rc" -ne 2 ] || [ "$(printf '%s' "$out" | grep -c '')" -ne 1 ] || ! grep -qF "allowed: crc, vdrc, bizon, mcnamara-falcon, table" <<<"$out"; then
  echo "FAIL: map --laws crc,random -> rc=$rc '$out'"; fail=1
fi
[ "$fail" -eq 0 ] && echo "law_table: all checks passed"
exit "$fail"
