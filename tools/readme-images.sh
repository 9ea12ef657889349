#!/usr/bin/env bash
# Regenerates every image the README shows, from the shipped scenes.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
lumen=target/release/lumen
out=docs/images
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
$lumen render scenes/showcase.ron -o $out/showcase.png -q
$lumen debug scenes/showcase.ron -o $out/showcase-debug.png --spacing 80 --length 28
$lumen render scenes/showcase.ron -o "$tmp/t.png" -q --aov diffuse,transmission,normal
for aov in diffuse transmission normal; do cp "$tmp/t.$aov.png" "$out/showcase-$aov.png"; done
# docs/gltf.md: the scene Blender's exporter wrote (tools/gltf/blender_scene.py), in
# Blender's watts (--light-scale π/683), and its overlay.
blender=tests/gltf/blender-scene.glb
$lumen render $blender -o $out/gltf-blender.png -q --light-scale 0.0046 --width 480 --height 300
$lumen debug $blender -o $out/gltf-blender-debug.png --light-scale 0.0046 --width 480 --height 300 --spacing 60 --length 24 2>/dev/null
# The page of `lumen serve` with a pinned pixel, taken by Debian's headless chromium.
(cd tests/browser && npm ci --no-audit --no-fund --silent)
LUMEN_BIN=$lumen node tests/browser/screenshot.mjs $out/serve.png
LUMEN_BIN=$lumen node tests/browser/screenshot3d.mjs $out/serve-3d.png
echo "regenerated $(ls $out | wc -l) images in $out"
