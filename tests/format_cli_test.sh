#!/usr/bin/env bash
# brickray brick / info / verify as a user meets them: a round trip, and bad input that must
# give one clear line on stderr, a non-zero exit and no output (or temporary) file left behind.
# Disk-full is exercised two ways: a 1 MiB tmpfs (ENOSPC; needs root to mount, skipped
# otherwise) and a file-size limit (ulimit -f with SIGXFSZ ignored, so writes fail with EFBIG).
set -u
brickray="$1"
out=$(mktemp -d)
cleanup() { mountpoint -q "$out/tiny" 2>/dev/null && umount "$out/tiny"; rm -rf "$out"; }
trap cleanup EXIT
. "$(dirname "$0")/cli_helpers.sh"  # fail, expect_error
no_leftovers() {  # no_leftovers FOLDER: no temporary (or partial) .brk files
  ls "$1" | grep -q "tmp-" && fail "a temporary file was left behind in $1: $(ls "$1")"
}

# Round trip through the command line.
"$brickray" brick --quiet gen:vessels:40x36x50 "$out/v.brk" --brick-size 16 --codec lz4 || fail "brick exited non-zero"
"$brickray" info "$out/v.brk" | grep -q "level" || fail "info lists no levels"
"$brickray" info --json "$out/v.brk" | grep -q '"compression_ratio"' || fail "info --json lacks compression_ratio"
"$brickray" verify --quiet "$out/v.brk" | grep -q ": ok" || fail "verify of a good file is not ok"
summary=$("$brickray" brick gen:shell:24 "$out/s.brk" 2>/dev/null) || fail "brick with summary"
printf '%s' "$summary" | grep -q "levels" || fail "brick summary '$summary'"

# Bad input.
expect_error "exists" brick gen:shell:16 "$out/v.brk"
"$brickray" brick --quiet --force gen:shell:16 "$out/v.brk" || fail "--force did not replace"
expect_error "does not exist" brick gen:shell:16 "$out/nodir/x.brk"
expect_error "no_such.raw" brick "$out/no_such.raw" "$out/x.brk" --format raw --dims 4,4,4 --type u8
head -c 100 /dev/zero > "$out/short.raw"
expect_error "short.raw" brick "$out/short.raw" "$out/x.brk" --format raw --dims 8,8,8 --type u8
expect_error "dim\|size" brick "$out/short.raw" "$out/x.brk" --format raw --dims 0,8,8 --type u8
expect_error "type" brick "$out/short.raw" "$out/x.brk" --format raw --dims 2,2,2 --type u3
expect_error "codec" brick gen:shell:16 "$out/x.brk" --codec brotli
expect_error "apron" brick gen:shell:16 "$out/x.brk" --apron 0
[ -e "$out/x.brk" ] && fail "a failed brick left $out/x.brk"
no_leftovers "$out"

# A corrupt file: verify and info name it and fail.
cp "$out/v.brk" "$out/bad.brk"
printf '\x55' | dd of="$out/bad.brk" bs=1 seek=5000 conv=notrunc status=none
expect_error "bad.brk" verify --quiet "$out/bad.brk"
head -c 3000 "$out/v.brk" > "$out/trunc.brk"
expect_error "truncated at offset 3000" info "$out/trunc.brk"

# Writes that fail: file-size limit (EFBIG), with SIGXFSZ ignored so that write() reports it.
mkdir "$out/limit"
err=$(bash -c "ulimit -f 64; trap '' XFSZ; exec '$brickray' brick --quiet gen:rock:128 '$out/limit/r.brk'" 2>&1); status=$?
[ $status -ne 0 ] || fail "brick under ulimit -f exited 0"
printf '%s' "$err" | grep -q "r.brk: cannot write .*File too large" || fail "EFBIG error: '$err'"
[ -z "$(ls "$out/limit")" ] || fail "brick under ulimit -f left $(ls "$out/limit")"

# A full disk (ENOSPC) on a 1 MiB tmpfs, when this user may mount one.
mkdir "$out/tiny"
if mount -t tmpfs -o size=1m tmpfs "$out/tiny" 2>/dev/null; then
  expect_error "No space left on device" brick --quiet gen:rock:128 "$out/tiny/r.brk"
  [ -z "$(ls "$out/tiny")" ] || fail "brick on a full disk left $(ls "$out/tiny")"
  umount "$out/tiny"
else
  echo "format_cli: skipped the ENOSPC check (cannot mount a tmpfs here)"
fi

if [ $failures -eq 0 ]; then echo "format_cli: all checks passed"; fi
exit $failures
