#!/usr/bin/env bash
# The G-code check against LinuxCNC's standalone interpreter: plan a roughing + finishing job on a
# steep-walled test surface, run `rs274` on it, and fail on a non-zero exit or an interpreter error.
# Usage: rs274_check.sh <appfab binary> <rs274 root (dpkg -x of linuxcnc-uspace + libboost-python1.74.0)>
set -euo pipefail
appfab="$1"
root="$2"
if [ ! -x "$root/usr/bin/rs274" ]; then
  echo "SKIPPED: no LinuxCNC rs274 interpreter in $root; get it with scripts/fetch-rs274 (apt-get download"
  echo "linuxcnc-uspace libboost-python1.74.0, dpkg -x into .cache/rs274; scripts/setup runs it)"
  exit 77
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
export LD_LIBRARY_PATH="$root/usr/lib:$root/usr/lib/x86_64-linux-gnu${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
"$appfab" -q cam testsurface --kind mesa --size-mm 8 --pixel-mm 0.1 --out "$work/mesa.exr" >/dev/null
for origin in model stock-corner stock-centre; do
  "$appfab" -q cam plan --heightmap "$work/mesa.exr" --machine generic-gcode --tool vbit:30:0.1:2 \
    --rough-tool flat:3 --stepover-mm 0.3 --stock-mm 20,20,5 --origin "$origin" --format gcode \
    --out "$work/job.nc" >/dev/null
  status=0
  "$root/usr/bin/rs274" -g -t "$root/usr/share/doc/linuxcnc/examples/sample-configs/common/tool.tbl" \
    "$work/job.nc" "$work/job.canon" </dev/null >"$work/log" 2>&1 || status=$?
  moves=$(grep -c -E 'STRAIGHT_(FEED|TRAVERSE)' "$work/job.canon" || true)
  lines=$(grep -c -E '^G[01] ' "$work/job.nc" || true)
  if [ "$status" -ne 0 ] || grep -qi "error\|nested\|unknown" "$work/log"; then
    echo "rs274 rejected the $origin job (exit $status):"; cat "$work/log"; exit 1
  fi
  # Every G0/G1 line of ours became one canonical move (the interpreter read the whole file).
  if [ "$moves" -lt "$lines" ]; then
    echo "rs274 produced $moves moves for $lines G0/G1 lines ($origin)"; exit 1
  fi
  echo "rs274: $origin job parsed, $moves canonical moves for $lines G0/G1 lines"
done
