#!/usr/bin/env bash
# Fuzzes one harness of the fuzz preset for a while (docs/testing.md "Fuzzing").
#   tests/fuzz/run.sh HARNESS SECONDS [WORK_FOLDER]
# New inputs go to WORK_FOLDER/HARNESS (default build/fuzz/corpus), never into the kept
# corpus under tests/fuzz/corpus; a finding is written as WORK_FOLDER/crash-* (or leak-,
# oom-, timeout-): minimise it with -minimize_crash=1, fix it, then keep it in
# tests/fuzz/corpus/HARNESS/found-WHAT so that CTest replays it.
set -euo pipefail
cd "$(dirname "$0")/../.."
harness=$1
seconds=$2
work=${3:-build/fuzz/corpus}
mkdir -p "$work/$harness"
# HDF5 (not instrumented) answers a damaged size with a malloc it checks for failure:
# let it fail instead of ASan aborting. C++ new of Burrow's own still aborts on it.
export ASAN_OPTIONS=${ASAN_OPTIONS:-allocator_may_return_null=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
exec "build/fuzz/bin/fuzz_$harness" -max_total_time="$seconds" -rss_limit_mb=2048 \
  -timeout=20 -artifact_prefix="$work/" -print_final_stats=1 \
  "$work/$harness" "tests/fuzz/corpus/$harness"
