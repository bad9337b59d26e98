#!/usr/bin/env bash
# `microbed run --validate` fails on an injected fault: exit status 3 and exactly one stderr line naming the
# violation; the same run without a fault exits 0. Needs a binary built with the fault-injection hook
# (-DMICROBED_FAULT_INJECTION=ON, the sanitize preset; ctest then sets MICROBED_FAULT_INJECTION=1);
# against any other build it prints SKIP and exits 77, which ctest reports as skipped.
# Usage: core_validate_faults.sh MICROBED SOURCE_DIR
set -u
bin="$1"
if [ "${MICROBED_FAULT_INJECTION:-0}" != 1 ]; then
  echo "SKIP: this build has no fault-injection hook (configure with -DMICROBED_FAULT_INJECTION=ON, as the sanitize preset does)"
  exit 77
fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
# A short validated run of the paper's default case with the contact model named (the default may change).
args=(run --validate --contact merge --warmup 3000 --cycles 20 --quiet)

out=$(MICROBED_FAULT= "$bin" "${args[@]}" 2>"$tmp/err"); rc=$?
if [ $rc -ne 0 ]; then echo "FAIL: the validated run without a fault exited $rc: $(head -c 300 "$tmp/err")"; fail=1
else echo "ok   no fault: exit 0"; fi

check() {  # FAULT@EVENT, an extended regex the one line must match after "validation failed: "
  local spec="$1" want="$2" rc lines
  MICROBED_FAULT="$spec" "$bin" "${args[@]}" >/dev/null 2>"$tmp/err"; rc=$?
  lines=$(grep -c '' "$tmp/err")
  if [ $rc -ne 3 ] || [ "$lines" -ne 1 ] || ! grep -qE -- "^microbed run: validation failed: ($want)" "$tmp/err"; then
    echo "FAIL: MICROBED_FAULT=$spec -> rc=$rc, $lines stderr lines: $(head -c 400 "$tmp/err") (want exit 3, one line with '$want')"
    fail=1
  else
    echo "ok   $spec: exit 3, $(cat "$tmp/err")"
  fi
}
check ledger@2000 "energy ledger off"
check below-plate@2000 "rod 0 below the plate"
check swapped-order@2000 "event order violated"
check missed-root@2000 "rod 0 below the plate|overlap of rods"
check ledger@1 "energy ledger off"
check plate-dissipation@2000 "impulse ledger off"
check stall@2000 "no progress"

# A bad fault spec is bad input: exit 2, one line naming it.
MICROBED_FAULT=typo@5 "$bin" "${args[@]}" >/dev/null 2>"$tmp/err"; rc=$?
if [ $rc -ne 2 ] || [ "$(grep -c '' "$tmp/err")" -ne 1 ] || ! grep -qF "MICROBED_FAULT 'typo'" "$tmp/err"; then
  echo "FAIL: MICROBED_FAULT=typo@5 -> rc=$rc: $(head -c 300 "$tmp/err")"; fail=1
else echo "ok   bad spec: exit 2, $(cat "$tmp/err")"; fi
exit $fail
