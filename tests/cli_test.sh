#!/usr/bin/env bash
# The brickray command as a user meets it: --help, --version, a render with stats, and bad
# input that must give one clear line on stderr, a non-zero exit and no output file.
set -u
brickray="$1"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
. "$(dirname "$0")/cli_helpers.sh"  # fail, expect_error

"$brickray" --help | grep -q "render" || fail "--help does not list render"
"$brickray" --help | grep -q "bench" || fail "--help does not list bench"
"$brickray" --version | grep -qE "^brickray [0-9]+\.[0-9]+\.[0-9]+$" || fail "--version"
"$brickray" render --help | grep -q -- "--stats-json" || fail "render --help lacks --stats-json"

# A render writes the image, prints its path, and writes flat JSON stats.
printed=$("$brickray" render --volume gen:shell:48 --size 64x48 --out "$out/a.png" --stats-json "$out/s.json") ||
  fail "render exited non-zero"
[ -s "$out/a.png" ] || fail "render wrote no image"
[ "$printed" = "$out/a.png" ] || fail "render printed '$printed', not the image path"
for key in frame_ms samples rays; do
  grep -q "\"$key\": [0-9]" "$out/s.json" || fail "stats JSON lacks $key: $(cat "$out/s.json")"
done
"$brickray" render --volume gen:rock:32 --size 32x32 --reference --orbit 10,20,0.4 --out "$out/r.exr" >/dev/null ||
  fail "reference render to EXR"
[ -s "$out/r.exr" ] || fail "no EXR written"

# --supersample N renders N x N rays per pixel and writes the image at the size asked for.
"$brickray" render --volume gen:shell:48 --size 64x48 --supersample 3 --out "$out/ss.png" >/dev/null ||
  fail "render --supersample 3"
size=$(python3 -c 'import struct, sys; print(*struct.unpack(">II", open(sys.argv[1], "rb").read(24)[16:24]))' "$out/ss.png")
[ "$size" = "64 48" ] || fail "--supersample 3 wrote a $size image, not 64 48"
cmp -s "$out/ss.png" "$out/a.png" && fail "--supersample 3 wrote the 1-ray image"
"$brickray" render --volume gen:shell:48 --size 64x48 --supersample 0 --out "$out/ss0.png" >/dev/null 2>&1 &&
  fail "--supersample 0 was accepted"

# An isosurface to EXR carries its depth as a Z channel.
"$brickray" render --volume gen:sphere:32 --size 33x33 --mode iso --iso 100 --out "$out/iso.exr" >/dev/null ||
  fail "iso render to EXR"
if command -v oiiotool >/dev/null; then
  oiiotool --info -v "$out/iso.exr" 2>/dev/null | grep -q "R, G, B, A, Z" || fail "iso EXR has no Z channel"
fi

# Streaming under a GPU budget: a .brk file rendered until a final frame, with the residency
# report; a budget too small for the view converges coarser and says so; info --working-set.
"$brickray" brick gen:vessels:64 "$out/v.brk" --brick-size 16 --quiet || fail "brick for streaming"
"$brickray" render --volume "$out/v.brk" --gpu-budget 8 --size 64x64 --out "$out/stream.png" \
  --stats-json "$out/stream.json" >/dev/null || fail "render --gpu-budget exited non-zero"
[ -s "$out/stream.png" ] || fail "render --gpu-budget wrote no image"
for key in frames bytes_read bytes_uploaded gpu_peak_bytes bricks_resident bricks_coarser; do
  grep -q "\"$key\": [0-9]" "$out/stream.json" || fail "streaming stats lack $key: $(cat "$out/stream.json")"
done
grep -q '"final": true' "$out/stream.json" || fail "an 8 MiB budget did not reach a final frame: $(cat "$out/stream.json")"
# The tool restarts itself with glibc's huge-page tunable (commands.h), unless told not to (or
# built with a sanitizer: ctest sets BRICKRAY_EXPECT_HUGE_PAGES=1 for the other builds).
if [ "${BRICKRAY_EXPECT_HUGE_PAGES:-0}" = 1 ]; then
  grep -q '"malloc_huge_pages": true' "$out/stream.json" || fail "no huge pages: $(cat "$out/stream.json")"
fi
BRICKRAY_HUGE_PAGES=0 "$brickray" render --volume "$out/v.brk" --gpu-budget 8 --size 16x16 \
  --out "$out/nohuge.png" --stats-json "$out/nohuge.json" >/dev/null || fail "BRICKRAY_HUGE_PAGES=0"
grep -q '"malloc_huge_pages": false' "$out/nohuge.json" || fail "huge pages despite BRICKRAY_HUGE_PAGES=0"
"$brickray" render --volume "$out/v.brk" --size 64x64 --out "$out/all.png" >/dev/null || fail "all-resident render"
if command -v oiiotool >/dev/null; then
  oiiotool --diff --fail 0.005 "$out/all.png" "$out/stream.png" >/dev/null ||
    fail "the streamed final frame differs from the all-resident render"
fi
budget=$("$brickray" render --volume "$out/v.brk" --gpu-budget 0.02 --size 32x32 --out "$out/x.png" 2>&1 >/dev/null)
printf '%s' "$budget" | grep -q "needs at least" || fail "a too-small budget: '$budget'"
"$brickray" info "$out/v.brk" --working-set --size 64x64 | grep -q "^  total" || fail "info --working-set"
"$brickray" info "$out/v.brk" --working-set --size 64x64 --json | grep -q '"stored_bytes"' ||
  fail "info --working-set --json"

# The reference renderer of a .brk file reads it brick by brick: the same image as the reference
# of the voxels it was bricked from (gen:shell records its full 0..255 range, so the TF maps alike).
"$brickray" brick gen:shell:40 "$out/s.brk" --brick-size 16 --quiet || fail "brick for the reference"
"$brickray" render --volume "$out/s.brk" --reference --size 32x32 --out "$out/ref-brk.png" >/dev/null ||
  fail "render --reference of a .brk file"
"$brickray" render --volume gen:shell:40 --reference --size 32x32 --out "$out/ref-gen.png" >/dev/null ||
  fail "render --reference of gen:shell:40"
cmp -s "$out/ref-brk.png" "$out/ref-gen.png" || fail "the .brk reference differs from the dense reference"

# Frame sequences: an orbit and a camera path render numbered images from one upload.
printed=$("$brickray" render --volume gen:shell:24 --size 32x32 --orbit-frames 3 --orbit 0,20,2 \
  --out "$out/orbit-%04d.png") || fail "render --orbit-frames exited non-zero"
[ "$(printf '%s\n' "$printed" | wc -l)" -eq 3 ] || fail "--orbit-frames 3 printed '$printed'"
for f in 0 1 2; do [ -s "$out/orbit-000$f.png" ] || fail "--orbit-frames wrote no orbit-000$f.png"; done
for pair in 01 12 02; do
  a=${pair:0:1} b=${pair:1:1}
  cmp -s "$out/orbit-000$a.png" "$out/orbit-000$b.png" && fail "orbit frames $a and $b are the same image"
done
echo '{"keyframes":[{"time":0,"eye":[60,12,12],"center":[12,12,12],"up":[0,0,1],"fov":30},
  {"time":2,"eye":[12,60,12],"center":[12,12,12],"up":[0,0,1],"fov":40}]}' > "$out/path.json"
"$brickray" render --volume gen:shell:24 --size 16x16 --camera-path "$out/path.json" --frames 2 \
  --mode iso --iso 100 --out "$out/path-%02d.exr" >/dev/null || fail "render --camera-path failed"
[ -s "$out/path-00.exr" ] && [ -s "$out/path-01.exr" ] || fail "--camera-path wrote no path-0N.exr"
# Three frames of the path: the first and last are single renders of their keyframes.
"$brickray" render --volume gen:shell:24 --size 24x24 --camera-path "$out/path.json" --frames 3 \
  --out "$out/kf-%02d.png" >/dev/null || fail "render --camera-path --frames 3"
n=$(ls "$out" | grep -c '^kf-')
[ "$n" -eq 3 ] || fail "--frames 3 wrote $n frames"
"$brickray" render --volume gen:shell:24 --size 24x24 --camera eye=60,12,12,center=12,12,12,up=0,0,1,fov=30 \
  --out "$out/kf-first.png" >/dev/null && cmp -s "$out/kf-00.png" "$out/kf-first.png" ||
  fail "the path's first frame is not the render of its first keyframe"
"$brickray" render --volume gen:shell:24 --size 24x24 --camera eye=12,60,12,center=12,12,12,up=0,0,1,fov=40 \
  --out "$out/kf-last.png" >/dev/null && cmp -s "$out/kf-02.png" "$out/kf-last.png" ||
  fail "the path's last frame is not the render of its last keyframe"

# Bad input: exit status, one line on stderr naming the problem, no image left behind.
expect_error "unknown generator\|unknown volume\|nosuch" render --volume gen:nosuch --out "$out/x.png"
expect_error "no such file" render --volume /no/such/file.raw --out "$out/x.png"
expect_error "size" render --volume gen:shell:16 --size 0x10 --out "$out/x.png"
expect_error "step" render --volume gen:shell:16 --step -1 --out "$out/x.png"
expect_error "interpolation" render --volume gen:shell:16 --interp cubic --out "$out/x.png"
expect_error "transfer function" render --volume gen:shell:16 --tf wobble --out "$out/x.png"
expect_error "no_such_preset.json" render --volume gen:shell:16 --tf "$out/no_such_preset.json" --out "$out/x.png"
echo '{"widgets":[{"value":[0.1,1],"gradient":[20,1e9],"color":[1,0.8,0.6],"opacity":0.3}]}' > "$out/edges.json"
"$brickray" render --volume gen:shell:24 --size 16x16 --tf2d "$out/edges.json" --out "$out/tf2d.png" >/dev/null \
  || fail "render --tf2d failed"
[ -s "$out/tf2d.png" ] || fail "no --tf2d image written"
"$brickray" render --volume gen:shell:24 --size 16x16 --tf2d "$out/edges.json" --reference --out "$out/tf2d-ref.png" \
  >/dev/null || fail "render --tf2d --reference failed"
echo '{"widgets":[{"value":[0,1]}]}' > "$out/bad2d.json"
expect_error "bad2d.json: widget 0: missing" render --volume gen:shell:16 --tf2d "$out/bad2d.json" --out "$out/x.png"
expect_error "no_such_2d.json" render --volume gen:shell:16 --tf2d "$out/no_such_2d.json" --out "$out/x.png"
expect_error "needs mode dvr" render --volume gen:shell:16 --tf2d "$out/edges.json" --mode iso --out "$out/x.png"
expect_error "excludes\|tf2d" render --volume gen:shell:16 --tf bone --tf2d "$out/edges.json" --out "$out/x.png"
expect_error "camera" render --volume gen:shell:16 --camera eye=1,2 --out "$out/x.png"
expect_error "orbit" render --volume gen:shell:16 --orbit 1,2 --out "$out/x.png"
expect_error "directory does not exist" render --volume gen:shell:16 --size 8x8 --out "$out/nodir/x.png"
expect_error "format" render --volume gen:shell:16 --size 8x8 --out "$out/x.bmp"
expect_error "error" render --no-such-option
expect_error "streams a .brk file" render --volume gen:shell:16 --gpu-budget 8 --out "$out/x.png"
expect_error "frame-number pattern" render --volume gen:shell:16 --size 8x8 --orbit-frames 2 --out "$out/x.png"
expect_error "frame-number pattern" render --volume gen:shell:16 --size 8x8 --camera-path "$out/path.json" \
  --frames 3 --out "$out/x.png"
echo '{"keyframes":[{"time":0,"center":[0,0,0],"up":[0,0,1]}]}' > "$out/nopath.json"
expect_error "nopath.json: keyframe 0: missing \"eye\"" render --volume gen:shell:16 --size 8x8 \
  --camera-path "$out/nopath.json" --frames 2 --out "$out/x-%04d.png"
expect_error "frames" render --volume gen:shell:16 --size 8x8 --camera-path "$out/path.json" --out "$out/x.png"
# brickray bench: each benchmark writes a whole CSV (a # line naming the GL renderer, the header,
# one row per configuration, positive figures); a bad option fails with one line and no CSV.
"$brickray" bench regions gen:shell:32 --tf ramp:0.95:1 --size 32 --rounds 1 --regions 4,8 \
  --csv "$out/regions.csv" >/dev/null || fail "bench regions exited non-zero"
"$brickray" bench tf-edit --volumes gen:shell:32,gen:shell:48 --rounds 1 --csv "$out/tf_edit.csv" \
  >/dev/null || fail "bench tf-edit exited non-zero"
check_csv() {  # check_csv FILE HEADER ROWS COLUMNS...: rows, and those columns positive numbers
  local file="$1" header="$2" rows="$3"; shift 3
  [ -s "$file" ] || { fail "bench wrote no $file"; return; }
  head -1 "$file" | grep -q "^# .\+, " || fail "$file: no '# RENDERER, ...' line first"
  [ "$(sed -n 2p "$file")" = "$header" ] || fail "$file header: $(sed -n 2p "$file")"
  [ "$(tail -n +3 "$file" | wc -l)" -eq "$rows" ] || fail "$file: not $rows rows: $(cat "$file")"
  tail -n +3 "$file" | awk -F, -v cols="$*" 'BEGIN { n = split(cols, c, " ") }
    { for (i = 1; i <= n; ++i) if ($c[i] !~ /^[0-9]+(\.[0-9]+)?$/ || $c[i] + 0 <= 0) bad = 1 }
    END { exit bad }' || fail "$file: columns $* are not all positive numbers: $(cat "$file")"
}
# 2 region sizes x 6 methods; map reads (column 8) are 0 for method none.
check_csv "$out/regions.csv" \
  "dataset,region,method,median_ms,min_ms,max_ms,samples_per_ray,map_reads_per_ray,skipmap_bytes,rebuild_ms" \
  12 2 4 5 6 7 9 10
check_csv "$out/tf_edit.csv" \
  "dataset,dims,bricks,regions,method,median_ms,min_ms,max_ms,bricks_occupied_tf,bricks_occupied_edit" \
  6 3 4 6 7 8 9 10
# first-light, skipping, residency at a CI-small size: the header and the rows.
"$brickray" bench first-light --volume-size 24 --size 16 --rounds 1 --csv "$out/first_light.csv" >/dev/null ||
  fail "bench first-light exited non-zero"
"$brickray" bench skipping gen:shell:32 --tf ramp:0.95:1 --size 16 --rounds 1 --csv "$out/skipping.csv" \
  >/dev/null || fail "bench skipping exited non-zero"
"$brickray" bench residency "$out/s.brk" --size 16 --budgets 8,16 --csv "$out/residency.csv" >/dev/null ||
  fail "bench residency exited non-zero"
# 2 volumes x (4 GPU methods + the CPU reference); skipping: 6 methods; residency: 2 budgets.
check_csv "$out/first_light.csv" \
  "volume,method,median_ms,ratio_to_bricked_linear,samples_per_ray,psnr_db" 10 3 4 5
check_csv "$out/skipping.csv" \
  "method,median_ms,speedup_vs_none,samples_per_ray,fewer_samples_vs_none,empty_sample_percent,map_reads_per_ray,rebuild_ms,rebuild_vs_voxel_classified" \
  6 2 3 4 5
check_csv "$out/residency.csv" \
  "budget_mib,region,pool_slots,frames,seconds,final,level_shift,bytes_read,working_set_bytes,read_ratio,gpu_peak_bytes,peak_over_budget,bricks_loaded,working_set_bricks" \
  2 1 2 3 4 5 8 9 10 11 12 13 14
awk -F, 'NR > 2 && $1 ~ /^chebyshev|^voxel/ { if (!($8 > 0)) exit 1; n++ } END { exit n != 3 }' \
  "$out/skipping.csv" || fail "skipping.csv lacks the three rebuild times: $(cat "$out/skipping.csv")"
awk -F, 'NR > 2 && $2 != "cpu-reference" && !($6 > 0) { exit 1 }' \
  "$out/first_light.csv" || fail "first_light.csv lacks a GPU method's PSNR: $(cat "$out/first_light.csv")"
awk -F, 'NR > 2 && $2 == 4 { small[$3] = $9 } NR > 2 && $2 == 8 { large[$3] = $9 }
  END { for (m in small) if (!(small[m] > large[m])) exit 1; exit length(small) != 6 }' "$out/regions.csv" ||
  fail "regions of 4 do not take more skip-map bytes than regions of 8: $(cat "$out/regions.csv")"
[ "$(tail -n +3 "$out/tf_edit.csv" | cut -d, -f3 | sort -u | tr '\n' ' ')" = "1 8 " ] ||
  fail "tf-edit brick counts of 32^3 and 48^3 are not 1 and 8: $(cat "$out/tf_edit.csv")"
# bench accuracy: a volume read whole and a .brk file streamed; skipping is lossless, so chebyshev
# has method none's PSNR at every step.
mkdir -p "$out/acc"
"$brickray" bench accuracy gen:shell:32 --tf ramp:0.95:1 --out "$out/acc" --size 24 --rounds 1 \
  --methods none,chebyshev --steps 0.5,1 --erts 1 --jitter 0,1 --shade 0,1 >/dev/null || fail "bench accuracy exited non-zero"
"$brickray" bench accuracy "$out/s.brk" --tf ramp:0.95:1 --out "$out/acc" --csv brk.csv --size 24 \
  --rounds 1 --methods none,chebyshev --steps 1 --erts 1 --gpu-budget 16 >/dev/null ||
  fail "bench accuracy of a .brk exited non-zero"
accuracy_header="dataset,method,step,ert,median_ms,min_ms,max_ms,samples_per_ray,psnr_db,fraction_over_2,jitter,psnr_box4_db,shade,preint,adaptive"
check_csv "$out/acc/accuracy.csv" "$accuracy_header" 16 3 5 6 7 8 9 12
check_csv "$out/acc/brk.csv" "$accuracy_header" 2 3 5 6 7 8 9 12
[ -s "$out/acc/reference.png" ] && [ -s "$out/acc/reference_shaded.png" ] || fail "bench accuracy wrote no reference.png or reference_shaded.png"
for f in accuracy brk; do
  awk -F, 'NR > 2 { p[$3 "," $11 "," $13 "," $2] = $9; steps[$3 "," $11 "," $13] = 1 }
    END { for (s in steps) if (p[s ",none"] != p[s ",chebyshev"]) exit 1 }' "$out/acc/$f.csv" ||
    fail "$f.csv: chebyshev's PSNR differs from none's: $(cat "$out/acc/$f.csv")"
done
grep -q "streamed under 16 MiB" "$out/acc/brk.csv" || fail "brk.csv does not say it streamed"
expect_error "--out $out/nosuch: directory does not exist" bench accuracy gen:shell:32 --out "$out/nosuch"
expect_error "regions 5: a region size must" bench regions gen:shell:32 --regions 5 --csv "$out/bad.csv"
expect_error "regions 0: a region size must" bench regions gen:shell:32 --regions 0 --csv "$out/bad.csv"
expect_error "unknown skipping method" bench tf-edit --volumes gen:shell:32 --methods fast --csv "$out/bad.csv"
expect_error "rounds" bench tf-edit --volumes gen:shell:32 --rounds 0 --csv "$out/bad.csv"
expect_error "unknown generator" bench tf-edit --volumes gen:shell:32,gen:nosuch --csv "$out/bad.csv"
expect_error "nosuch.brk: cannot open" bench residency "$out/nosuch.brk" --csv "$out/bad.csv"
expect_error "budget" bench residency "$out/s.brk" --budgets 0 --csv "$out/bad.csv"
# A two-channel MetaImage: render and brick take --channel; without it, one line says how many.
python3 -c 'import struct, sys
sys.stdout.buffer.write(b"ObjectType = Image\nNDims = 3\nDimSize = 16 16 16\nElementType = MET_UCHAR\n"
  b"ElementNumberOfChannels = 2\nElementDataFile = LOCAL\n"
  + bytes(v for i in range(4096) for v in (i % 251, 255 * ((i // 16) % 16 > 7))))' > "$out/two.mha"
"$brickray" render --volume "$out/two.mha" --channel 1 --tf ramp:100:200 --size 32x32 --out "$out/c1.png" >/dev/null ||
  fail "render --channel 1 of a two-channel MetaImage"
[ -s "$out/c1.png" ] || fail "render --channel wrote no image"
"$brickray" brick "$out/two.mha" "$out/c0.brk" --channel 0 --quiet || fail "brick --channel 0"
"$brickray" brick "$out/two.mha" "$out/each.brk" --channel all --quiet || fail "brick --channel all"
[ -s "$out/each_c0.brk" ] && [ -s "$out/each_c1.brk" ] || fail "--channel all did not write each_c0.brk and each_c1.brk"
"$brickray" info "$out/each_c1.brk" | grep -q "channel 1 of 2" || fail "each_c1.brk is not channel 1: $("$brickray" info "$out/each_c1.brk")"
expect_error "--channel 'red': expected a channel number or all" brick "$out/two.mha" "$out/x.brk" --channel red
rm -f "$out/each_c0.brk" "$out/each_c1.brk"
expect_error "two.mha: has 2 channels: choose one with --channel 0..1" render --volume "$out/two.mha" --out "$out/x.png"
expect_error "not to gen" render --volume gen:shell:16 --channel 1 --out "$out/x.png"
rm -f "$out/c1.png" "$out/c0.brk"
# A DICOM folder of three series (pydicom's test files): info lists them, brick wants --series.
dicom=/usr/lib/python3/dist-packages/pydicom/data/test_files/dicomdirtests/98892001
ct=1.3.6.1.4.1.5962.1.1.0.0.0.1194734704.16302.0.6
if [ -d "$dicom" ] && "$brickray" info "$dicom" >"$out/series.txt" 2>&1; then
  grep -q "3 DICOM series" "$out/series.txt" || fail "info $dicom: $(cat "$out/series.txt")"
  grep -q "$ct  CT 'SmartScore - Gated 0.5 sec', 5 slices, 16x16x5, spacing 0.488281,0.488281,2.5" \
    "$out/series.txt" || fail "info does not list the CT series: $(cat "$out/series.txt")"
  expect_error "holds 3 DICOM series: choose one with --series" brick "$dicom" "$out/x.brk"
  "$brickray" brick "$dicom" "$out/ct.brk" --series "$ct" --quiet || fail "brick --series $ct"
  "$brickray" info "$out/ct.brk" | grep -q "16x16x5 f32, spacing 0.488281,0.488281,2.5" ||
    fail "ct.brk: $("$brickray" info "$out/ct.brk")"
  expect_error "--series applies to DICOM folders" brick gen:shell:16 "$out/x.brk" --series "$ct"
  rm -f "$out/ct.brk" "$out/series.txt"
fi
[ -e "$out/x.brk" ] && fail "a failed brick left $out/x.brk"
[ -e "$out/bad.csv" ] && fail "a failed bench left $out/bad.csv"
[ -e "$out/x.png" ] && fail "a failed render left $out/x.png"
ls "$out" | grep -q tmp && fail "a temporary file was left behind: $(ls "$out")"

if [ $failures -eq 0 ]; then echo "cli: all checks passed"; fi
exit $failures
