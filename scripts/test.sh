#!/usr/bin/env bash
# The tests: installs what is missing, builds, and runs every test with ctest, first in the
# release build, then under AddressSanitizer + UndefinedBehaviorSanitizer.
#   scripts/test.sh            both builds (what CI runs)
#   scripts/test.sh release    one preset only (release or asan)
#   scripts/test.sh fuzz       the libFuzzer harnesses only (below)
# The slowest cases run CI-sized (BRICKRAY_TEST_QUICK: fewer levels, frames and kills, each
# still against its oracle) in both builds; BRICKRAY_TEST_FULL=1 runs them at full size.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
brickray_install_packages
# Real volumes from Debian's archive (no install); their tests skip if this cannot run.
bash scripts/fetch_data.sh >&2 || echo "warning: could not fetch the real volumes; their tests will be skipped" >&2
# The tree is formatted (.clang-format); a change that is not fails here, before any build.
echo "== format: clang-format --dry-run -Werror" >&2
git ls-files '*.cpp' '*.h' | xargs clang-format --dry-run -Werror
# fuzz: the libFuzzer harnesses (fuzz/, clang) built by the fuzz preset and run on their corpora
# for BRICKRAY_CI_FUZZ_SECONDS (default 15) each, two at a time (scripts/fuzz.sh), after the
# suites when no preset is named.
run_fuzz() {
  echo "== fuzz: build and run" >&2
  BRICKRAY_FUZZ_JOBS=2 bash scripts/fuzz.sh "${BRICKRAY_CI_FUZZ_SECONDS:-15}"
}
if [ "${1:-}" = fuzz ]; then
  run_fuzz
  exit 0
fi
if [ "${BRICKRAY_TEST_FULL:-0}" != 1 ]; then export BRICKRAY_TEST_QUICK=1; fi
presets=("${@:-release asan}")
# shellcheck disable=SC2206
presets=(${presets[@]})
for preset in "${presets[@]}"; do
  echo "== $preset: build" >&2
  # The asan build replays the fuzz corpora as tests unless the fuzz stage, which runs the same
  # corpora under ASan, follows (no preset named: what CI runs).
  replay=ON
  if [ $# -eq 0 ]; then replay=OFF; fi
  brickray_build "$preset" "-DBRICKRAY_FUZZ_REPLAY=$replay"
  echo "== $preset: test" >&2
  if [ "$preset" = asan ]; then
    # LeakSanitizer's tracer thread now and then crashes while llvmpipe's threads exit
    # ("Tracer caught signal 11 ... LeakSanitizer has encountered a fatal error") after a test
    # has passed; a real leak or error fails the rerun too, so one rerun is allowed.
    ctest --preset "$preset" -j "$(nproc)" --repeat until-pass:2
  else
    ctest --preset "$preset" -j "$(nproc)"
  fi
done
if [ $# -eq 0 ]; then run_fuzz; fi
