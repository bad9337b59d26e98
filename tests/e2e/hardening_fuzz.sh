#!/usr/bin/env bash
# CI fuzz step: a short libFuzzer run of every target (scripts/fuzz --seconds 3) when clang++
# is available; otherwise it prints SKIP with the reason and exits 77 (ctest reports it as skipped). Uses the prebuilt clang folder build/fuzz when present
# (MICROBED_FUZZ_BUILD overrides), otherwise configures it and builds only the fuzz targets.
# usage: hardening_fuzz.sh MICROBED_BINARY SOURCE_DIR
set -uo pipefail
src="$2"
if ! command -v clang++ >/dev/null; then echo "SKIP: clang++ not found, no fuzzing"; exit 77; fi
build="${MICROBED_FUZZ_BUILD:-$src/build/fuzz}"
out=$("$src/scripts/fuzz" --seconds "${MICROBED_FUZZ_SECONDS:-3}" --build "$build" 2>&1)
rc=$?
echo "$out"
if [ $rc -ne 0 ]; then echo "FAIL hardening_fuzz: scripts/fuzz exited $rc"; exit 1; fi
