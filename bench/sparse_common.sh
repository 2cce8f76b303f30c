# Sourced by the sparse level-set benchmarks (scale.sh, big_levelset.sh), not run.
# needs_vdb_tool SCRIPT: stops SCRIPT with one line when vdb_tool is missing.
needs_vdb_tool() {
  command -v vdb_tool >/dev/null || { echo "$1: needs vdb_tool (apt-get install libopenvdb-tools)" >&2; exit 1; }
}
# csv_preamble SCRIPT BRICKRAY COLUMNS: the machine, its load and the brickray version as
# comment lines, then the column names.
csv_preamble() {
  echo "# bench/$1: $(nproc) cores, $(free -g | awk '/Mem:/ {print $2}') GiB, load before $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
  echo "# $("$2" --version)"
  echo "$3"
}
# measure OUT CMD...: runs CMD, writes "seconds peak_rss_kib" to OUT
measure() {
  local out="$1"; shift
  /usr/bin/time -f "%e %M" -o "$out" "$@" >/dev/null
}
