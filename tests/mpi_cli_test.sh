#!/usr/bin/env bash
# `mpirun -np N brickray render` as a user runs it: the same options as one process, the same
# PNG bytes with exact compositing, rank 0 alone writing the image and the stats (with every
# rank's part), and bad input ending the whole job with one clear error and no image.
set -u
brickray="$1"
mpirun="$2"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
. "$(dirname "$0")/cli_helpers.sh"  # fail
export OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_ALLOW_RUN_AS_ROOT=1 \
  OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
run() { "$mpirun" --oversubscribe -np "$@"; }

"$brickray" brick gen:vessels:50x37x43 "$out/v.brk" --brick-size 8 --codec lz4 --quiet ||
  fail "brick"
view=(--volume "$out/v.brk" --orbit 30,20,2.2 --size 64x48 --tf ramp:0.15:0.8 --gpu-budget 64
  --method chebyshev-aniso --interp linear-exact)
"$brickray" render "${view[@]}" --out "$out/one.png" >/dev/null || fail "one process"
for ranks in 2 3; do
  printed=$(run $ranks "$brickray" render "${view[@]}" --out "$out/n$ranks.png" \
    --stats-json "$out/n$ranks.json") || fail "mpirun -np $ranks render exited non-zero"
  [ "$printed" = "$out/n$ranks.png" ] || fail "-np $ranks printed '$printed', not one path"
  cmp -s "$out/one.png" "$out/n$ranks.png" || fail "-np $ranks image differs from one process's"
  grep -q "\"ranks\": $ranks" "$out/n$ranks.json" || fail "-np $ranks stats: $(cat "$out/n$ranks.json")"
  [ "$(grep -o '"rank": ' "$out/n$ranks.json" | wc -l)" -eq $ranks ] ||
    fail "-np $ranks stats lack a rank's part"
  grep -q '"compositing": "exact"' "$out/n$ranks.json" || fail "-np $ranks: not exact compositing"
done
# Parallel compositing: the same view within float rounding (8-bit: at most one level).
run 3 "$brickray" render "${view[@]}" --composite parallel --out "$out/par.png" >/dev/null ||
  fail "--composite parallel"
python3 - "$out/one.png" "$out/par.png" <<'PY' || fail "--composite parallel differs by more than one level"
import struct, sys, zlib
def pixels(path):  # 8-bit RGB(A) PNG rows, unfiltered
    data = open(path, "rb").read()
    at, idat = 8, b""
    while at < len(data):
        n, kind = struct.unpack(">I4s", data[at:at + 8])
        if kind == b"IHDR": w, h, depth, colour = struct.unpack(">IIBB", data[at + 8:at + 18])
        if kind == b"IDAT": idat += data[at + 8:at + 8 + n]
        at += 12 + n
    bpp = {2: 3, 6: 4}[colour]
    raw, rows, prev = zlib.decompress(idat), [], bytearray(w * bpp)
    for y in range(h):
        f, line = raw[y * (w * bpp + 1)], bytearray(raw[y * (w * bpp + 1) + 1:(y + 1) * (w * bpp + 1)])
        for i in range(len(line)):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line)); prev = line
    return b"".join(rows)
a, b = pixels(sys.argv[1]), pixels(sys.argv[2])
sys.exit(0 if len(a) == len(b) and max(abs(x - y) for x, y in zip(a, b)) <= 1 else 1)
PY
# Bad input ends every rank: one error line from the rank that found it, non-zero, no image.
err=$(run 2 "$brickray" render --volume gen:sphere:32 --out "$out/bad.png" 2>&1 >/dev/null) &&
  fail "a generator under mpirun was accepted"
printf '%s' "$err" | grep -q "mpirun renders a .brk file" || fail "error: $err"
[ -e "$out/bad.png" ] && fail "a failed distributed render left an image"
run 2 "$brickray" render "${view[@]}" --composite sideways --out "$out/bad2.png" >/dev/null 2>&1 &&
  fail "--composite sideways was accepted"
[ -e "$out/bad2.png" ] && fail "a bad --composite left an image"

[ $failures -eq 0 ] && echo "mpi cli: all passed"
exit $((failures > 0))
