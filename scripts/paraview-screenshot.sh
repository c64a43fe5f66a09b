#!/usr/bin/env bash
# A screenshot of ParaView's window with the Sharp Isosurface filter applied
# and its property panel showing, under Xvfb. Needs a built tree
# (cmake --build build) and the test data (ctest -R ffi_data).
# usage: scripts/paraview-screenshot.sh BUILD-DIR OUT.png
set -euo pipefail
build=$(realpath "$1")
out=$(realpath -m "$2")
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends xvfb xauth x11-apps imagemagick xdotool >/dev/null
fi
export SHREC_PLUGIN="$build/lib/paraview-plugins/SharpIsosurface/SharpIsosurface.so"
export SHREC_VOLUME="$build/tests/ffi/data/flange-ct.nrrd"
here=$(dirname "$(realpath "$0")")
xvfb-run -a -s "-screen 0 1600x1000x24" bash -c "
  paraview -geometry 1600x1000+0+0 --script='$here/paraview_panel.py' &
  pv=\$!
  sleep 25
  # The welcome dialog of a first start, if any, closed with its own key.
  xdotool search --name 'Welcome to ParaView' key --window %@ Escape 2>/dev/null || true
  sleep 2
  xwd -root -silent | convert xwd:- '$out'
  kill \$pv
" || true
[ -s "$out" ] && echo "screenshot: $out"
