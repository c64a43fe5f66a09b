#!/usr/bin/env bash
# Installs what the example needs, builds shrec, generates a TwoCubes volume
# with exact gradients and its ideal mesh, extracts it with SHREC and two
# baselines, rebuilds the ideal mesh with shrec remesh, and prints the
# quality figures of each mesh.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq build-essential pkg-config libfontconfig1-dev libfreetype-dev fonts-dejavu-core >/dev/null
fi
[ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"
cargo build --release -q -p shrec-cli
shrec=target/release/shrec
out=${OUT:-example-out}
mkdir -p "$out"
$shrec gen twocubes --seed 1 -o "$out/twocubes.nrrd" --grad-out "$out/twocubes-grad.nrrd" --ideal-out "$out/twocubes-ideal.ply"
for m in shrec dualmc mc; do
  $shrec extract "$out/twocubes.nrrd" --grad "$out/twocubes-grad.nrrd" --method $m -o "$out/twocubes-$m.ply"
  $shrec eval "$out/twocubes-$m.ply" --ideal "$out/twocubes-ideal.ply" --volume "$out/twocubes.nrrd"
done
# The ideal mesh rebuilt through its signed distance (shrec remesh), judged
# against itself: the remeshing path on the same part.
$shrec remesh "$out/twocubes-ideal.ply" --cubes 150 -o "$out/twocubes-remeshed.ply"
$shrec eval "$out/twocubes-remeshed.ply" --ideal "$out/twocubes-ideal.ply"
echo "meshes written to $out/"
