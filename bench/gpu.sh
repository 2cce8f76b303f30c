#!/usr/bin/env bash
# The GPU run (issue 14, item 6): on a machine with an NVIDIA GPU and no display, one script that
# builds the release preset, checks that OpenGL runs on that GPU through EGL (not on llvmpipe),
# runs the GPU test suites, then the headline benchmarks, peer-free, each writing CSV under
# OUTDIR:
#   accuracy_*.csv   speed against accuracy (`bench accuracy`: every method x step x early
#                    termination, PSNR to the CPU reference): the MRI and the CT when
#                    scripts/fetch_data.sh has fetched them, and generated shell and vessels;
#   skipping.csv     every skipping method against none on a sparse volume;
#   first_light.csv  hardware and shader trilinear, nearest, bricks against one texture;
#   tf_edit.csv      transfer-function edit latency against brick count;
#   residency.csv    a 1024-wide streamed volume under GPU budgets of 64 MiB to 1 GiB.
# OUTDIR/summary.txt lists the GL renderer, each stage's seconds and exit status. Sized to finish
# in under 8 minutes on an H100 with 16 cores (the CPU reference is most of it). --quick shrinks
# every size, to try the script on llvmpipe (with --allow-software) in a few minutes.
#
# usage: bench/gpu.sh [OUTDIR=gpu-results] [--allow-software] [--skip-build] [--quick]
# On the device machines of this project, EGL may need NVIDIA's vendor file:
#   __EGL_VENDOR_LIBRARY_FILENAMES=/usr/local/nvidia/share/glvnd/egl_vendor.d/10_nvidia.json
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
out="gpu-results" software=0 build=1 quick=0
for arg in "$@"; do
  case "$arg" in
    --allow-software) software=1 ;;
    --skip-build) build=0 ;;
    --quick) quick=1 ;;
    -*) echo "gpu.sh: unknown option $arg" >&2; exit 2 ;;
    *) out="$arg" ;;
  esac
done
mkdir -p "$out" && out=$(realpath "$out")
summary="$out/summary.txt"
brickray="$root/build/release/tools/brickray"
: > "$summary"
note() { echo "$*" | tee -a "$summary"; }

# stage NAME CMD...: runs CMD, logs it to OUTDIR/NAME.log, records its seconds and status.
status=0
stage() {
  local name="$1"; shift
  local start=$SECONDS
  "$@" > "$out/$name.log" 2>&1
  local rc=$?
  note "$name: $((SECONDS - start)) s, exit $rc"
  [ $rc -eq 0 ] || status=1
  return $rc
}

if [ $build -eq 1 ]; then
  stage build bash -c "cd '$root' && cmake --preset release && cmake --build --preset release -j$(nproc)" ||
    { note "gpu.sh: the build failed, see $out/build.log"; exit 1; }
fi
[ -x "$brickray" ] || { note "gpu.sh: $brickray missing (build first)"; exit 1; }
note "# $("$brickray" --version), $(nproc) cores, $(date -u +%FT%TZ)"

# Which GL the process gets: the first line of a tiny benchmark's CSV names it.
"$brickray" bench first-light --csv "$out/gl_probe.csv" --volume-size 16 --size 16 --rounds 1 \
  > /dev/null 2>&1
renderer=$(head -1 "$out/gl_probe.csv" 2>/dev/null)
rm -f "$out/gl_probe.csv"
note "# GL: ${renderer:-unknown}"
if [[ "$renderer" == *llvmpipe* || -z "$renderer" ]] && [ $software -eq 0 ]; then
  note "gpu.sh: OpenGL is not on a GPU here (${renderer:-no context}); --allow-software runs anyway"
  exit 1
fi

if [ $quick -eq 1 ]; then
  size=64 rounds=1 vsize=64 budgets=16,64 tests_quick=1 shell=gen:shell:96 vessels=gen:vessels:64
else
  size=512 rounds=3 vsize=256 budgets=64,128,256,1024 tests_quick=0 shell=gen:shell:256 vessels=gen:vessels:256
fi

# The GPU suites: everything that opens a GL context, full-sized unless --quick.
stage tests bash -c "cd '$root/build/release' && BRICKRAY_TEST_QUICK=$tests_quick ctest -j4 \
  -R 'Gl|Gpu|Lod|LevelSet|Skip|Residency|Streaming|Preint|Shade|Jitter|Soak|Orientation|render' \
  --output-on-failure"

accuracy() {  # NAME VOLUME TF
  mkdir -p "$out/accuracy_$1"
  stage "accuracy_$1" "$brickray" bench accuracy "$2" --tf "$3" --out "$out/accuracy_$1" \
    --name "$1" --size "$size" --rounds "$rounds" --erts 1,0.99 &&
    cp "$out/accuracy_$1/accuracy.csv" "$out/accuracy_$1.csv"
}
mri="$root/data-cache/ch2better.nii.gz" ct="$root/data-cache/stent_128x128x256_i16.nhdr"
if [ -s "$mri" ]; then accuracy mri "$mri" default; else note "# no MRI: scripts/fetch_data.sh"; fi
if [ -s "$ct" ]; then accuracy ct "$ct" vessels; else note "# no CT: scripts/fetch_data.sh"; fi
accuracy shell "$shell" ramp:0.95:1
accuracy vessels "$vessels" vessels

stage skipping "$brickray" bench skipping "$shell" --tf ramp:0.95:1 --csv "$out/skipping.csv" \
  --size "$size" --rounds "$rounds"
stage first_light "$brickray" bench first-light --csv "$out/first_light.csv" \
  --volume-size "$vsize" --size "$size" --rounds "$rounds"
stage tf_edit "$brickray" bench tf-edit --csv "$out/tf_edit.csv" --rounds "$rounds" \
  --volumes "$shell"
brk="$out/residency.brk"
if stage residency_brick "$brickray" brick "gen:vessels:$((vsize * 4))" "$brk" --force --quiet \
     --no-sync; then
  stage residency "$brickray" bench residency "$brk" --csv "$out/residency.csv" \
    --size "$size" --budgets "$budgets"
fi
rm -f "$brk"
note "# total $SECONDS s; CSVs in $out"
exit $status
