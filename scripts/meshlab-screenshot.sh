#!/usr/bin/env bash
# A screenshot of MeshLab with the Sharp Remesh (SHREC) dialog open and its
# result applied to fandisk, under Xvfb (found through MeshLab's filter
# search box). Needs the built private prefix (cmake --build build).
# usage: scripts/meshlab-screenshot.sh BUILD-DIR fandisk.off OUT.png
set -euo pipefail
prefix=$(realpath "$1")/meshlab-prefix
mesh=$(realpath "$2")
out=$(realpath -m "$3")
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends xvfb xauth xdotool imagemagick >/dev/null
fi
cp /usr/bin/meshlab "$prefix/bin/meshlab"
xvfb-run -a -s "-screen 0 1400x900x24" bash -c "
  '$prefix/bin/meshlab' '$mesh' >/dev/null 2>&1 &
  pid=\$!
  sleep 8
  xdotool mousemove 911 46 click 1        # the filter search box
  sleep 1
  xdotool type --delay 60 'Sharp Remesh'
  sleep 1.5
  xdotool key Down Return                 # opens the filter's dialog
  sleep 3
  xdotool mousemove 303 376 click 1       # Apply
  sleep 6
  xdotool mousemove 700 650
  sleep 2
  import -window root -crop 935x725+0+0 '$out'
  kill \$pid
" || true
[ -s "$out" ] && echo "screenshot: $out"
