#!/usr/bin/env bash
# One long libFuzzer run per named target (tests/fuzz/README.md, "Longer runs"), one after the other:
#   tests/fuzz/long-run.sh OUT NAME... [-- LIBFUZZER_ARGS...]
# NAME: stream_parser bus faults scenario urdf walk_config (or "all"). OUT keeps, per target, the binary
# the run used (copied first, so that a rebuild during the run cannot change it), the corpus (kept and
# grown across runs), the findings, the log and a .time file (start, end, commit, exit status).
# Defaults: -runs=10000000 -seed=1 -timeout=10 -rss_limit_mb=2048; LIBFUZZER_ARGS are added after them
# (a later -runs= or -seed= wins). ASAN_OPTIONS defaults to the cheaper allocator bookkeeping the
# README's one-off runs used; set ASAN_OPTIONS to change it. Needs the fuzz build of .ci/test
# (BUILD, default build/release).
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
usage() { echo "usage: $0 OUT NAME... [-- LIBFUZZER_ARGS...]   (NAME: all ${targets[*]})" >&2; exit 2; }
targets=(stream_parser bus faults scenario urdf walk_config)
module_of() {
  case "$1" in
    stream_parser) echo protocols ;;
    walk_config) echo controller ;;
    bus | faults | scenario | urdf) echo sim ;;
    *) return 1 ;;
  esac
}
[ $# -ge 2 ] || usage
out="$1"; shift
names=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  if [ "$1" = all ]; then names+=("${targets[@]}"); else module_of "$1" >/dev/null || usage; names+=("$1"); fi
  shift
done
[ "${1:-}" = "--" ] && shift
[ ${#names[@]} -gt 0 ] || usage
build="${BUILD:-$root/build/release}"
bin="$build/tests/fuzz"
export ASAN_OPTIONS="${ASAN_OPTIONS:-malloc_context_size=0:quarantine_size_mb=16}"
commit="$(git -C "$root" rev-parse --short HEAD 2>/dev/null || echo unknown)"
mkdir -p "$out/bin" "$out/corpus" "$out/artifacts" "$out/logs"
status=0
for n in "${names[@]}"; do
  m="$(module_of "$n")"
  [ -x "$bin/fuzz_$n" ] || { echo "$0: $bin/fuzz_$n is missing: build with ./.ci/test first (clang needed)" >&2; exit 1; }
  cp "$bin/fuzz_$n" "$out/bin/"
  seeds=()
  [ -d "$build/tests/fuzz-seeds/$n" ] && seeds+=("$build/tests/fuzz-seeds/$n")
  if [ -d "$root/tests/$m/fuzz/seeds/$n" ]; then seeds+=("$root/tests/$m/fuzz/seeds/$n"); else seeds+=("$root/tests/$m/fuzz/seeds"); fi
  dict=()
  [ -f "$root/tests/$m/fuzz/$n.dict" ] && dict=("-dict=$root/tests/$m/fuzz/$n.dict")
  mkdir -p "$out/corpus/$n"
  log="$out/logs/$n.log"
  echo "start $(date -u +%FT%TZ) commit $commit ASAN_OPTIONS=$ASAN_OPTIONS" > "$out/logs/$n.time"
  cmd=("$out/bin/fuzz_$n" -runs=10000000 -seed=1 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
       "${dict[@]}" "-artifact_prefix=$out/artifacts/$n-" "$@" "$out/corpus/$n" "${seeds[@]}")
  echo "+ ${cmd[*]}" > "$log"
  rc=0
  "${cmd[@]}" >> "$log" 2>&1 || rc=$?
  echo "end $(date -u +%FT%TZ) exit $rc" >> "$out/logs/$n.time"
  echo "$n: exit $rc, $(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}') executions ($log)"
  [ $rc -eq 0 ] || status=1
done
exit $status
