#!/usr/bin/env bash
# Debian's MeshLab 2020.09 source package (its src/common and vcglib headers,
# which no -dev package installs) into DEST. Adds a deb-src entry for the
# machine's bookworm mirror when there is none. usage: meshlab-source.sh DEST
set -euo pipefail
dest=$(realpath -m "$1")
if [ -d "$dest/src/common" ]; then echo "MeshLab source in $dest"; exit 0; fi
if ! grep -rqs "deb-src" /etc/apt/sources.list /etc/apt/sources.list.d/; then
  cat > /etc/apt/sources.list.d/shrec-meshlab-src.sources <<'SRC'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
  apt-get update -qq
fi
work=$(mktemp -d)
(cd "$work" && apt-get source -qq meshlab >/dev/null 2>&1)
mkdir -p "$(dirname "$dest")"
rm -rf "$dest"
mv "$work"/meshlab-*/ "$dest"
rm -rf "$work"
echo "MeshLab source in $dest"
