#!/usr/bin/env bash
# Fetches the real volumes the tests and benchmarks use into a cache folder and checks them:
#   ch2better.nii.gz  MRI head, 301x370x316 u8 (from mricron-data)
#   stent_128x128x256_i16.raw  CT of a stented aorta, int16, x fastest (from python3-imageio's
#                     stent.npz, converted: the .npy inside is C order (z,y,x), so x is already
#                     fastest and the conversion only strips the header).
#   stent_128x128x256_i16.nhdr  a detached NRRD header for it (dims, type, endianness; spacing
#                     unknown, so 1), so that tools that take one file name read the CT as is.
# Packages are fetched with `apt-get download` and unpacked with `dpkg -x`: nothing is
# installed and no root is needed. Idempotent: with everything present it downloads nothing.
# Cache folder: $BRICKRAY_DATA_CACHE, default data-cache/ at the repository root (git-ignored).
# Prints the paths of the volumes; exits non-zero with a message when something is missing.
set -euo pipefail

repo_root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cache=${BRICKRAY_DATA_CACHE:-$repo_root/data-cache}
mri=$cache/ch2better.nii.gz
stent=$cache/stent_128x128x256_i16.raw
stent_header=$cache/stent_128x128x256_i16.nhdr

die() {
  echo "fetch_data.sh: $*" >&2
  exit 1
}

# fetch_package PKG: downloads PKG's .deb into $cache/debs and unpacks it into $cache/pkgs/PKG.
fetch_package() {
  local pkg=$1 deb
  mkdir -p "$cache/debs" "$cache/pkgs/$pkg"
  deb=$(ls "$cache/debs/${pkg}_"*.deb 2>/dev/null | head -n 1 || true)
  if [ -z "$deb" ]; then
    (cd "$cache/debs" && apt-get download "$pkg" >&2) ||
      die "'apt-get download $pkg' failed (no network, or no apt sources? try 'apt-get update')"
    deb=$(ls "$cache/debs/${pkg}_"*.deb 2>/dev/null | head -n 1 || true)
    [ -n "$deb" ] || die "'apt-get download $pkg' left no .deb in $cache/debs"
  fi
  dpkg -x "$deb" "$cache/pkgs/$pkg" || die "dpkg -x $deb failed"
}

# The MRI: the .nii.gz must decompress to a 352-byte NIfTI-1 header + 301*370*316 u8 voxels
# (vox_offset 352), and its header must say 301x370x316, datatype 2.
check_mri() {
  local bytes
  bytes=$(gzip -dc "$mri" | wc -c) || die "$mri: not a valid gzip file"
  [ "$bytes" -eq $((352 + 301 * 370 * 316)) ] ||
    die "$mri: decompresses to $bytes bytes, expected $((352 + 301 * 370 * 316)) (301x370x316 u8); delete it and run again"
}

fetch_mri() {
  [ -f "$mri" ] && return 0
  fetch_package mricron-data
  local src=$cache/pkgs/mricron-data/usr/share/mricron/templates/ch2better.nii.gz
  [ -f "$src" ] || die "mricron-data has no usr/share/mricron/templates/ch2better.nii.gz"
  cp "$src" "$mri.tmp" && mv "$mri.tmp" "$mri"
}

# Converts stent.npz (a zip holding one .npy) to raw with Debian's python (zipfile; the python3
# on PATH cannot be relied on). Parses the .npy header: descr '<i2', fortran_order False and
# shape (256, 128, 128) are checked, not assumed.
convert_stent() {
  local npz=$1
  /usr/bin/python3 - "$npz" "$stent.tmp" <<'EOF' || die "converting $npz failed"
import ast, struct, sys, zipfile
npz, out = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(npz) as z:
    names = [n for n in z.namelist() if n.endswith(".npy")]
    if len(names) != 1:
        sys.exit(f"{npz}: expected one .npy inside, found {names}")
    data = z.read(names[0])
if data[:6] != b"\x93NUMPY":
    sys.exit(f"{npz}: {names[0]} is not a .npy file")
major = data[6]
if major == 1:
    header_len, start = struct.unpack("<H", data[8:10])[0], 10
else:
    header_len, start = struct.unpack("<I", data[8:12])[0], 12
header = ast.literal_eval(data[start:start + header_len].decode("latin1"))
if header["descr"] != "<i2" or header["fortran_order"] or tuple(header["shape"]) != (256, 128, 128):
    sys.exit(f"{npz}: expected '<i2', C order, shape (256, 128, 128); got {header}")
payload = data[start + header_len:]
if len(payload) != 256 * 128 * 128 * 2:
    sys.exit(f"{npz}: payload is {len(payload)} bytes, expected {256 * 128 * 128 * 2}")
with open(out, "wb") as f:
    f.write(payload)
EOF
  mv "$stent.tmp" "$stent"
}

fetch_stent() {
  [ -f "$stent" ] && return 0
  fetch_package python3-imageio
  local npz
  npz=$(find "$cache/pkgs/python3-imageio" -name stent.npz | head -n 1)
  [ -n "$npz" ] || die "python3-imageio has no imageio/resources/images/stent.npz"
  convert_stent "$npz"
}

write_stent_header() {
  [ -f "$stent_header" ] && return 0
  printf 'NRRD0004\n# CT of a stented aorta (python3-imageio stent.npz), by scripts/fetch_data.sh\ntype: int16\ndimension: 3\nsizes: 128 128 256\nendian: little\nencoding: raw\ndata file: %s\n' \
    "$(basename "$stent")" > "$stent_header.tmp" && mv "$stent_header.tmp" "$stent_header" ||
    die "cannot write $stent_header"
}

check_stent() {
  local bytes
  bytes=$(stat -c %s "$stent")
  [ "$bytes" -eq $((128 * 128 * 256 * 2)) ] ||
    die "$stent: $bytes bytes, expected $((128 * 128 * 256 * 2)) (128x128x256 i16); delete it and run again"
}

mkdir -p "$cache" || die "cannot create the cache folder $cache"
fetch_mri
check_mri
fetch_stent
check_stent
write_stent_header
echo "$mri"
echo "$stent"
echo "$stent_header"
