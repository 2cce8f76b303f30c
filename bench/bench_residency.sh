#!/usr/bin/env bash
# The residency budget sweep: bricks a generated sparse volume of 8 GiB dense equivalent
# (gen:shell:2048, u8; once, kept in WORKDIR), then streams one view of it under each budget
# from a cold start (`brickray bench residency`), and charts the CSV (bench/plot_residency.py, matplotlib:
# apt-get install python3-matplotlib).
#   bench/bench_residency.sh BUILD_DIR [WORKDIR=/tmp/brickray-bench] [SIZE=2048] [BUDGETS=64,128,256,1024]
set -eu
build=$(realpath "$1")
work="${2:-/tmp/brickray-bench}"
size="${3:-2048}"
budgets="${4:-64,128,256,1024}"
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"
brk="$work/shell$size.brk"
if [ ! -s "$brk" ]; then
  echo "# bricking gen:shell:$size into $brk" >&2
  /usr/bin/time -f "# bricking: %e s, peak RSS %M KiB" "$build/tools/brickray" brick "gen:shell:$size" "$brk" --quiet
fi
"$build/tools/brickray" info "$brk" | head -12 >&2
csv="$work/residency.csv"
"$build/tools/brickray" bench residency "$brk" --size 512 --budgets "$budgets" --tf ramp:0.6:1 --orbit 30,20,1.6 \
  --csv "$csv" >&2
cat "$csv"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  /usr/bin/python3 "$here/plot_residency.py" "$csv" "$work/residency.png"
  echo "# chart: $work/residency.png" >&2
else
  echo "# no chart: apt-get install python3-matplotlib" >&2
fi
