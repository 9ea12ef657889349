#!/usr/bin/env bash
# Every image the tests compare, rendered by the lumen of commit BASE and by this checkout's, each
# compared with this checkout's f64 render (`--precision f64`, the reference): one line per image,
# "identical", "closer" (RMS to the reference no larger) or "FARTHER".
#   bash tools/bench/images.sh 650a1e1            # ~3 min on 2 cores after the builds
# Scenes: every shipped and hard scene, and the peers' 10k blob if $BLOB names its RON file.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BASE=${1:?usage: images.sh BASE_COMMIT}
WORK=${WORK:-/tmp/lumen-images}
mkdir -p "$WORK/before" "$WORK/after" "$WORK/ref"
if [ ! -d "$WORK/base" ]; then
  git -C "$ROOT" worktree add --detach "$WORK/base" "$BASE" >/dev/null
fi
(cd "$WORK/base" && cargo build --release --quiet --bin lumen)
(cd "$ROOT" && cargo build --release --quiet -p lumen -p lumen-bench --bin lumen --bin exr-diff)
old="$WORK/base/target/release/lumen"
new="$ROOT/target/release/lumen"
diff="$ROOT/target/release/exr-diff"
scenes=$(ls "$ROOT"/scenes/*.ron "$ROOT"/scenes/hard/*.ron ${BLOB:-})
for s in $scenes; do
  name=$(basename "$(dirname "$s")")_$(basename "$s" .ron)
  # Scenes the base commit cannot read (added since) are rendered by the new binary only.
  if ! "$old" render "$s" -o "$WORK/before/$name.exr" --quiet 2>/dev/null; then
    echo "$name: new scene (not in $BASE)"
    continue
  fi
  "$new" render "$s" -o "$WORK/after/$name.exr" --quiet
  "$new" render "$s" -o "$WORK/ref/$name.exr" --quiet --precision f64
  printf '%-40s %s\n' "$name" "$("$diff" "$WORK/before/$name.exr" "$WORK/after/$name.exr" "$WORK/ref/$name.exr")"
done
