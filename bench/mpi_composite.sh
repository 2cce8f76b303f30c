#!/usr/bin/env bash
# Distributed rendering (issue 17): `mpirun -np N brickray render` of one .brk view at several
# image sizes and rank counts, both compositing modes, against one process in the same run.
# Per run: wall time, the slowest rank's render, compositing (after a barrier in parallel
# mode), the most bytes one rank received, the bytes all ranks sent, and the largest rank RSS.
# Ranks beyond the cores are oversubscribed, so times here say what compositing costs, not
# what a cluster gains. Writes WORKDIR/mpi_composite.csv.
#
# usage: bench/mpi_composite.sh BRICKRAY [VOLUME=gen:vessels:128] [SIZES="128 256 512"]
#                               [RANKS="2 3 4 8"] [WORKDIR=/tmp/brickray-mpi]
set -eu
brickray=$(realpath "$1")
volume="${2:-gen:vessels:128}"
sizes="${3:-128 256 512}"
ranks="${4:-2 3 4 8}"
work="${5:-/tmp/brickray-mpi}"
mkdir -p "$work"
cd "$work"
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_ALLOW_RUN_AS_ROOT=1 \
  OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
"$brickray" brick "$volume" v.brk --brick-size 16 --codec lz4 --force --quiet
view=(--volume v.brk --orbit 30,20,2.0 --tf ramp:0.15:0.8 --gpu-budget 256
  --method chebyshev-aniso --interp linear-exact)
csv=mpi_composite.csv
echo "ranks,size,compositing,wall_s,render_ms_max,wait_ms_max,composite_ms_max,bytes_received_max,bytes_sent_total,rss_mib_max,equal_to_one" > "$csv"
now() { date +%s.%N; }
for size in $sizes; do
  t0=$(now)
  "$brickray" render "${view[@]}" --size "${size}x$size" --out "one_$size.png" --stats-json "one_$size.json" >/dev/null
  t1=$(now)
  echo "1,$size,one,$(echo "$t1 - $t0" | bc),,,,0,0,,1" >> "$csv"
  for n in $ranks; do
    for mode in exact parallel; do
      out="n${n}_${size}_$mode"
      t0=$(now)
      mpirun --oversubscribe -np "$n" "$brickray" render "${view[@]}" --size "${size}x$size" \
        --composite "$mode" --out "$out.png" --stats-json "$out.json" >/dev/null
      t1=$(now)
      same=0
      cmp -s "one_$size.png" "$out.png" && same=1
      /usr/bin/python3 - "$out.json" "$n" "$size" "$mode" "$(echo "$t1 - $t0" | bc)" "$same" >> "$csv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
r = s["per_rank"]
print(",".join(str(v) for v in [sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5],
    round(max(x["render_ms"] for x in r), 2), round(max(x["wait_ms"] for x in r), 2),
    round(max(x["composite_ms"] for x in r), 2), max(x["bytes_received"] for x in r),
    sum(x["bytes_sent"] for x in r), round(max(x["peak_rss_kib"] for x in r) / 1024, 1),
    sys.argv[6]]))
PY
    done
  done
done
cat "$csv"
