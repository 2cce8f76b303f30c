#!/usr/bin/env bash
# Builds the fuzz preset (clang, libFuzzer, ASan + UBSan) and runs every harness of fuzz/ for
# SECONDS each (default 60) on a scratch copy of its committed corpus (fuzz/corpus/NAME; new
# inputs go to the copy, never into the tree) with its dictionary (fuzz/dict/NAME.dict).
#   scripts/fuzz.sh [SECONDS] [NAME...]   every harness, or the named ones
#   BRICKRAY_FUZZ_JOBS=N                  harnesses run N at a time (default 1)
#   BRICKRAY_FUZZ_OUT=DIR                 logs, corpora and findings (default build/fuzz/runs)
# Exits non-zero on any finding (a crash, a sanitizer report, an exception that is not an
# Error, a BR_CHECK abort, a timeout, an allocation above 256 MiB), naming the harness and
# the input that triggered it (kept under DIR/findings/).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
brickray_install_packages

seconds=${1:-60}
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -eq 0 ] && harnesses=(brk raw nrrd nifti metaimage tiff vdb zarr tf tf2d camera_path script specs)
jobs=${BRICKRAY_FUZZ_JOBS:-1}
# Absolute: fuzz_script works in its scratch folder (relative names in a script resolve there).
out=$(realpath -m "${BRICKRAY_FUZZ_OUT:-build/fuzz/runs}")

echo "== fuzz: build (clang)" >&2
brickray_build fuzz >/dev/null
rm -rf "$out/corpus" "$out/findings"
mkdir -p "$out/findings"

max_len() {  # the .brk and .vdb seeds are the largest inputs (a VDB tree's top node alone is 8 KiB)
  case "$1" in brk | vdb) echo 16384 ;; *) echo 4096 ;; esac
}

run_one() {  # run_one NAME: fuzzes one harness, prints its summary line, fails on a finding
  local name=$1 corpus="$out/corpus/$1" log="$out/$1.log"
  mkdir -p "$corpus"
  cp fuzz/corpus/"$name"/* "$corpus"/
  local rc=0 scratch
  # A scratch TMPDIR per harness: the harness writes its inputs there; removed after the run.
  scratch=$(mktemp -d)
  TMPDIR=$scratch ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "build/fuzz/fuzz/fuzz_$name" "$corpus" -dict="fuzz/dict/$name.dict" \
    -max_len="$(max_len "$name")" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 \
    -malloc_limit_mb=256 -print_final_stats=1 -artifact_prefix="$out/findings/$name-" \
    >"$log" 2>&1 || rc=$?
  rm -rf "$scratch"
  local execs cov
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | cut -d' ' -f2)
  if [ "$rc" -ne 0 ]; then
    local input
    input=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    echo "FINDING in fuzz_$name: ${input:-see $log} (log: $log)"
    grep -m3 -E 'ERROR|runtime error|terminate|CHECK failed|Timeout|out-of-memory' "$log" | sed 's/^/  /'
    return 1
  fi
  echo "fuzz_$name: ${execs:-?} executions, cov ${cov:-?}, ${seconds} s, no finding"
}
export -f run_one max_len
export out seconds

echo "== fuzz: ${#harnesses[@]} harnesses, ${seconds} s each, $jobs at a time" >&2
printf '%s\n' "${harnesses[@]}" | xargs -P "$jobs" -I{} bash -c 'run_one "$1"' _ {} || {
  echo "fuzz: findings above (inputs under $out/findings/)" >&2
  exit 1
}
