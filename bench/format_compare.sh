#!/usr/bin/env bash
# Two builds of brickray on the same inputs (docs/BENCHMARKS.md, "Format 3: regions of Data
# bricks only"): each source bricked by both (default options), then for each file its size,
# the header's index and region section sizes, `info` and a one-frame streamed iso render
# (`--gpu-budget 1024 --size 256x256`), time and peak RSS (/usr/bin/time), and whether the two
# images are byte-identical. Run it twice and read the second run: the first warms the page
# cache. Sources are NAME=SPEC:ISO triples, e.g. shell512=gen:shell:512:128.
#
# usage: bench/format_compare.sh OLD_BRICKRAY NEW_BRICKRAY WORKDIR NAME=SPEC:ISO...
set -eu
old=$(realpath "$1") new=$(realpath "$2") work="$3"
shift 3
mkdir -p "$work"
cd "$work"
header() {  # version, index bytes, region section bytes (0 before format 3)
    python3 -c "
import struct, sys
h = open(sys.argv[1], 'rb').read(128)
v, = struct.unpack_from('<I', h, 8); i, = struct.unpack_from('<Q', h, 24)
r, = struct.unpack_from('<Q', h, 96)
print(v, i, r if v >= 3 else 0)" "$1"
}
for arg in "$@"; do
    name=${arg%%=*} rest=${arg#*=}
    spec=${rest%:*} iso=${rest##*:}
    for v in old new; do
        bin=$old
        [ $v = new ] && bin=$new
        f=${name}_$v.brk
        [ -f "$f" ] || /usr/bin/time -f "%e %M" -o brick_$f.t "$bin" brick "$spec" "$f" --quiet --force --no-sync
        /usr/bin/time -f "%e %M" -o info.t "$bin" info "$f" > /dev/null
        /usr/bin/time -f "%e %M" -o render.t "$bin" render --volume "$f" --gpu-budget 1024 \
            --size 256x256 --mode iso --iso "$iso" --out "${name}_$v.png" > /dev/null 2>&1
        echo "$name $v bytes=$(stat -c %s "$f") version,index,regions=$(header "$f")" \
            "info_s,KiB=$(cat info.t) render_s,KiB=$(cat render.t)"
    done
    cmp -s "${name}_old.png" "${name}_new.png" && echo "$name images identical" ||
        echo "$name images DIFFER"
done
