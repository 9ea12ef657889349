#!/usr/bin/env bash
# Where one whole `lumen render` process of the peers' 1M-triangle blob spends its time, by phase.
#   bash tools/bench/profile.sh BIN [BIN2]        # e.g. /work/ref/lumen target/release/lumen
#   ROUNDS=3 RON=/tmp/lumen-peers/out/blob_1m.ron FREQ=999 bash tools/bench/profile.sh BIN BIN2
# Records each binary's process with `perf record` (call graphs unwound from DWARF: the release
# build has no frame pointers) and prints a markdown table: the share of the samples of each
# phase, attributed by call-graph ancestry (a sample belongs to the phase of its nearest frame,
# leaf first, that names one; a sample in the kernel is "page faults / kernel"). The RON is the
# peers' (tools/bench/peers.sh writes it, SIZES=1m is enough). perf comes from apt (linux-perf)
# when missing. ROUNDS (default 1) records each binary that many times, alternating, and pools the
# samples. Output in $OUT: profile_<n>_<round>.data, profile_<n>.txt (perf script), profile.md.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
WORK=${WORK:-/tmp/lumen-peers}
RON=${RON:-$WORK/out/blob_1m.ron}
OUT=${OUT:-$WORK/out/profile}
FREQ=${FREQ:-999}
ROUNDS=${ROUNDS:-1}
[ $# -ge 1 ] || { echo "usage: $0 BIN [BIN2]" >&2; exit 2; }
[ -f "$RON" ] || { echo "$RON: missing (SIZES=1m bash tools/bench/peers.sh writes it)" >&2; exit 2; }
if ! command -v perf >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq linux-perf >/dev/null
fi
mkdir -p "$OUT"
# ROUNDS alternating records of the binaries (BIN, BIN2, BIN, ...), each one's samples pooled.
bins=(); for bin in "$@"; do bins+=("$(realpath "$bin")"); done
for r in $(seq "$ROUNDS"); do
  for n in "${!bins[@]}"; do
    data=$OUT/profile_${n}_$r.data
    echo "== ${bins[$n]}, round $r (load average: $(cut -d' ' -f1-3 /proc/loadavg))" >&2
    perf record -q -F "$FREQ" --call-graph dwarf,32768 -o "$data" -- \
      "${bins[$n]}" render "$RON" -o "$OUT/profile_$n.png" --quiet
  done
done
# Unwinding and the inlined frames' names (from the line tables) take perf script a while.
dumps=()
for n in "${!bins[@]}"; do
  : > "$OUT/profile_$n.txt"
  for r in $(seq "$ROUNDS"); do
    perf script -i "$OUT/profile_${n}_$r.data" -F comm,tid,ip,sym,dso,srcline --inline --full-source-path \
      >> "$OUT/profile_$n.txt" 2>/dev/null
  done
  dumps+=("${bins[$n]}=$OUT/profile_$n.txt")
done
python3 "$ROOT/tools/bench/profile_phases.py" "${dumps[@]}" | tee "$OUT/profile.md"
