#!/usr/bin/env bash
# Sharp Remesh from Blender's UI, under Xvfb: once it runs to the end, once
# cancelled with Esc (xdotool), checking the UI stayed responsive.
# usage: modal_cancel.sh ZIP MESH.off OUTDIR
set -euo pipefail
zip=$1 mesh=$2 out=$3
here=$(dirname "$(realpath "$0")")
mkdir -p "$out"
export BLENDER_USER_SCRIPTS="$out/user/scripts" BLENDER_USER_CONFIG="$out/user/config"
run() {
  local cancel=$1 log="$out/modal-$1.log"
  rm -f "$out/modal-$cancel.json"
  xvfb-run -a -s "-screen 0 1280x800x24" bash -c "
    blender --factory-startup --python '$here/modal_cancel.py' -- '$zip' '$mesh' '$out/modal-$cancel.json' $cancel >'$log' 2>&1 &
    pid=\$!
    if [ $cancel = 1 ]; then
      for i in \$(seq 1 200); do grep -q SHREC_MODAL_STARTED '$log' && break; sleep 0.1; done
      sleep 0.3
      # No window manager under Xvfb: focus follows the pointer.
      xdotool mousemove 640 400 key Escape
    fi
    wait \$pid
  " || echo "(blender exited non-zero after the run; the record decides)"
  cat "$out/modal-$cancel.json"; echo
}
run 0
run 1
python3 - "$out" <<'PY'
import json, sys
done, cancelled = (json.load(open(f"{sys.argv[1]}/modal-{c}.json")) for c in (0, 1))
ok = True
for name, r, want in (("to the end", done, True), ("cancelled", cancelled, False)):
    good = r["invoke"] == ["RUNNING_MODAL"] and r["result_object"] == want
    print(f"{name}: invoke {r['invoke']}, result object {r['result_object']}, "
          f"{r['seconds']:.1f} s, longest gap between UI timers {1e3 * r['longest_gap_between_ui_timers']:.0f} ms "
          f"over {r['timer_beats']} beats", "ok" if good else "FAIL")
    ok &= good
sys.exit(0 if ok else 1)
PY
