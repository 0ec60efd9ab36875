#!/usr/bin/env bash
# Renders the picture gallery of the README: the six basic expressions (front and
# three-quarter) and four blends between them (front), settled, as small PNGs in docs/gallery/.
# Needs a Vulkan device; headless machines use Mesa's software one (lavapipe).
# Usage: scripts/gallery.sh [SIZE]   (default 256: 256x256 pixels)
set -euo pipefail
cd "$(dirname "$0")/.."
size="${1:-256}"
out=docs/gallery
mkdir -p "$out"
cargo build --release --quiet --bin talking-head
bin="${CARGO_TARGET_DIR:-target}/release/talking-head"
for emotion in joy sadness anger fear disgust surprise; do
  for camera in front three-quarter; do
    "$bin" render --emotion "$emotion" --camera "$camera" --size "${size}x${size}" \
      --png "$out/$emotion-$camera.png" >/dev/null
  done
done
for emotion in upset nervous pleased bored; do
  "$bin" render --emotion "$emotion" --size "${size}x${size}" --png "$out/$emotion-front.png" >/dev/null
done
echo "gallery written to $out/"
