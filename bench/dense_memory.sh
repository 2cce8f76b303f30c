#!/usr/bin/env bash
# Bricking a dense raw volume under `brick --memory` (issue 13): one pass of whole planes
# against bands of rows at each limit, time and peak RSS, beside a plain read of the same bytes
# (the disk's bound on this machine) and `brickray --help` (the binary's own memory, which every
# limit includes). The raw is a smooth f32 field made once with numpy (or random bytes without
# it). Writes WORKDIR/dense_memory.csv. Compare within one run: these machines are noisy.
#
# usage: bench/dense_memory.sh BRICKRAY [DIMS=1024,1024,512] [LIMITS="256 192 160"]
#                              [WORKDIR=/tmp/brickray-dense]
here=$(cd "$(dirname "$0")" && pwd)
set -eu
brickray=$(realpath "$1")
dims="${2:-1024,1024,512}"
limits="${3:-256 192 160}"
work="${4:-/tmp/brickray-dense}"
. "$here/sparse_common.sh"
mkdir -p "$work"
cd "$work"
IFS=, read -r X Y Z <<< "$dims"
label="${X}x${Y}x${Z}"
raw="dense_${label}_f32.raw"
if [ ! -f "$raw" ]; then
  if /usr/bin/python3 -c "import numpy" 2>/dev/null; then
    /usr/bin/python3 - "$raw" "$X" "$Y" "$Z" <<'PY'
import sys, numpy as np
path, X, Y, Z = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
y, x = np.mgrid[0:Y, 0:X].astype(np.float32)
with open(path, "wb") as f:
    for z in range(Z):
        v = np.sin(x * 0.05) * np.cos(y * 0.03) * np.sin(z * 0.04) + 0.001 * ((x * 7 + y * 13 + z * 3) % 17)
        f.write(v.astype(np.float32).tobytes())
PY
  else
    head -c $((X * Y * Z * 4)) /dev/urandom > "$raw"
  fi
fi
csv="$work/dense_memory.csv"
csv_preamble dense_memory.sh "$brickray" "dims,memory_mib,seconds,peak_rss_mib,passes" > "$csv"
measure read.t dd if="$raw" of=/dev/null bs=4M status=none
read -r s k < read.t; echo "$label,plain read,$s,$((k / 1024))," | tee -a "$csv"
measure help.t "$brickray" --help
read -r s k < help.t; echo "$label,--help,$s,$((k / 1024))," | tee -a "$csv"
for limit in 0 $limits; do
  if /usr/bin/time -f "%e %M" -o brick.t "$brickray" brick "$raw" dense.brk --dims "$dims" \
       --type f32 --force --no-sync --memory "$limit" > brick.out 2>&1; then
    passes=$(sed -n 's/.*in \([0-9]*\) passes.*/\1/p' brick.out)
    read -r s k < brick.t
    echo "$label,$limit,$s,$((k / 1024)),${passes:-0}" | tee -a "$csv"
  else
    echo "# --memory $limit refused: $(tail -1 brick.out)" | tee -a "$csv"
  fi
done
rm -f dense.brk
echo "$csv"
