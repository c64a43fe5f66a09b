#!/usr/bin/env bash
# Makes docs/images/cranium.png: installs what it needs, builds shrec, extracts
# the bone surface of Debian's InVesalius head CT (Cranium.inv3, package
# invesalius-examples) with the default method and computed gradients, prints
# the mesh's quality figures and renders it headless (VTK under Xvfb).
# ISO=... sets the isovalue in HU (default 400, bone); OUT=... the folder of
# the mesh and statistics (default target/cranium).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq build-essential pkg-config libfontconfig1-dev libfreetype-dev fonts-dejavu-core \
    invesalius-examples python3-vtk9 xvfb xauth >/dev/null
fi
[ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"
cargo build --release -q -p shrec-cli
shrec=${CARGO_TARGET_DIR:-target}/release/shrec
ct=/usr/share/doc/invesalius-examples/examples/Cranium.inv3
iso=${ISO:-400}
out=${OUT:-target/cranium}
mkdir -p "$out" docs/images
$shrec extract "$ct" --iso "$iso" -o "$out/cranium.ply" --stats-json "$out/cranium-stats.json"
$shrec eval "$out/cranium.ply" --volume "$ct"
# Debian's python3-vtk9 is built for Debian's own interpreter.
xvfb-run -a -s "-screen 0 1280x1024x24" /usr/bin/python3 scripts/render_cranium.py \
  "$out/cranium.ply" docs/images/cranium.png
