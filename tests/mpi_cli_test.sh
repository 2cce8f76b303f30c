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
maxdiff=$(python3 "$(dirname "$0")/pngstat.py" --max-diff "$out/one.png" "$out/par.png")
[ "$maxdiff" -le 1 ] || fail "--composite parallel differs by $maxdiff levels from one process"
# Bad input ends every rank: one error line from the rank that found it, non-zero, no image.
err=$(run 2 "$brickray" render --volume gen:sphere:32 --out "$out/bad.png" 2>&1 >/dev/null) &&
  fail "a generator under mpirun was accepted"
printf '%s' "$err" | grep -q "mpirun renders a .brk file" || fail "error: $err"
[ -e "$out/bad.png" ] && fail "a failed distributed render left an image"
run 2 "$brickray" render "${view[@]}" --composite sideways --out "$out/bad2.png" >/dev/null 2>&1 &&
  fail "--composite sideways was accepted"
[ -e "$out/bad2.png" ] && fail "a bad --composite left an image"

# Commands that are not distributed refuse to run N times over (brick: N writers of one file).
err=$(run 2 "$brickray" brick gen:sphere:16 "$out/s.brk" --quiet 2>&1 >/dev/null) &&
  fail "brick under mpirun was accepted"
printf '%s' "$err" | grep -q "only render is distributed" || fail "brick under mpirun: $err"
[ -e "$out/s.brk" ] && fail "brick under mpirun wrote a file"

[ $failures -eq 0 ] && echo "mpi cli: all passed"
exit $((failures > 0))
