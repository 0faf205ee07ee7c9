#!/usr/bin/env bash
# Run the libFuzzer targets of tests/fuzz and report, per target, the
# executions and the crashes (a crash, leak, timeout or sanitizer report
# is a failure: the script exits 1 and keeps the reproducer).
#
#   tests/fuzz/run.sh BUILD_DIR --seconds S   # smoke: S seconds per target (CI)
#   tests/fuzz/run.sh BUILD_DIR --runs N      # long run: N executions per target
#   (both: whichever comes first)
#   [--only TARGET] [--out DIR]               # one target; where to keep logs
#   [--timeout S]                             # one input's limit (default 10 s;
#                                             # more at nice 19 on a busy machine)
#
# BUILD_DIR is a clang build with -Dfuzz=true:
#   CC=clang meson setup build-fuzz -Dfuzz=true -Dtests=false -Db_lundef=false
#   meson compile -C build-fuzz
# Each target starts from its checked-in seeds (tests/fuzz/corpus/TARGET)
# copied to a scratch corpus, so the checked-in one never changes.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:?usage: run.sh BUILD_DIR (--seconds S | --runs N) [--only T] [--out DIR]}
shift
seconds="" runs="" only="" out="" timeout=10
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    *) echo "run.sh: unknown argument $1" >&2; exit 2 ;;
  esac
done
[ -n "$seconds$runs" ] || { echo "run.sh: give --seconds or --runs" >&2; exit 2; }
out=${out:-$(mktemp -d /tmp/hc-fuzz-XXXXXX)}
mkdir -p "$out"
targets="fuzz_spec fuzz_sweep_request fuzz_router fuzz_bearer fuzz_client_reply"
[ -n "$only" ] && targets=$only

# Leaks are errors (LeakSanitizer runs at the end of each input batch);
# UBSan aborts (-fno-sanitize-recover=all at build time).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

failed=0
printf '%-20s %12s %10s %8s %s\n' target executions exec/s crashes log
for t in $targets; do
  bin="$build/tests/fuzz/$t"
  if [ ! -x "$bin" ]; then
    echo "run.sh: $bin is missing (build with -Dfuzz=true)" >&2
    failed=1
    continue
  fi
  work="$out/$t"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp "$here/corpus/$t/"* "$work/corpus/"
  # Both given: whichever comes first.
  limit=()
  [ -n "$runs" ] && limit+=(-runs="$runs")
  [ -n "$seconds" ] && limit+=(-max_total_time="$seconds")
  # -timeout: one input running that long is a hang; -rss_limit_mb: a
  # blow-up.
  "$bin" "${limit[@]}" -timeout="$timeout" -rss_limit_mb=2048 -max_len=16384 \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/" \
    "$work/corpus" > "$work/log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log" | tail -1)
  # crash-, leak-, timeout-, oom- files; slow-unit- ones (an input over 10 s
  # on a busy machine) are kept but are no failure.
  crashes=$(find "$work/artifacts" -type f ! -name 'slow-unit-*' | wc -l)
  if [ "$rc" -ne 0 ] && [ "$crashes" -eq 0 ]; then crashes=1; fi
  printf '%-20s %12s %10s %8s %s\n' "$t" "${execs:-?}" "${rate:-?}" "$crashes" "$work/log"
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    failed=1
    grep -E 'ERROR|SUMMARY|==[0-9]+==|runtime error' "$work/log" | head -20 >&2
    ls "$work/artifacts" >&2
  fi
done
exit $failed
