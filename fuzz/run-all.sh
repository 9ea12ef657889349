#!/bin/sh
# Runs every fuzz target for SECONDS (default 620) one after the other (one job at a time:
# the machine is shared). Minimise afterwards with `cargo +nightly fuzz cmin TARGET`.
set -u
cd "$(dirname "$0")"
secs=${1:-620}
for t in ron_scene obj render_tiny ray gltf; do
    echo "== $t $(date -u +%T)"
    # The corpus to grow, then read-only seeds: the shipped scenes and the bad-input corpus.
    case $t in
        obj) seeds="../tests/bad/meshes" ;;
        ray) seeds="" ;;
        gltf) seeds="../tests/gltf ../tests/gltf/bad" ;;
        *) seeds="../scenes ../tests/bad" ;;
    esac
    RAYON_NUM_THREADS=1 nice -n 10 cargo +nightly fuzz run "$t" "corpus/$t" $seeds -- \
        -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1 \
        > "logs/$t.log" 2>&1
    echo "== $t exit $? $(date -u +%T)"
done
