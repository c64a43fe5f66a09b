#!/usr/bin/env bash
# Extracts the sharp CAD meshes of Debian's libcgal-demo (not committed to
# the repository) into DEST (default target/cgal-meshes), as NAME.off.
# Used by scripts/test-all.sh for the remeshing tests and by
# scripts/remesh_peers.py for the comparison with Blender's Remesh modifier.
set -euo pipefail
cd "$(dirname "$0")/.."
dest=${1:-target/cgal-meshes}
archive=/usr/share/doc/libcgal-dev/data.tar.gz
if [ ! -f "$archive" ]; then
  echo "error: $archive not found: apt-get install libcgal-demo" >&2
  exit 1
fi
names="fandisk anchor joint blade rotor turbine pinion couplingdown part spool cross dragknob itemb oblong tripod"
members=$(for n in $names; do printf 'data/meshes/%s.off ' "$n"; done)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck disable=SC2086
tar -xzf "$archive" -C "$tmp" $members
mkdir -p "$dest"
mv "$tmp"/data/meshes/*.off "$dest"/
echo "$(echo $names | wc -w) CAD meshes in $dest"
