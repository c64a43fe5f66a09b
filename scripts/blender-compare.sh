#!/usr/bin/env bash
# The add-on against Blender's Remesh (SHARP) and Volume to Mesh on a turned
# box and a CAD mesh, each result measured with `shrec eval --ideal` against
# the input mesh; a Markdown table on stdout and records in OUTDIR.
# usage: scripts/blender-compare.sh BUILD-DIR OUTDIR [fandisk.off]
set -euo pipefail
build=$(realpath "$1")
out=$(realpath -m "$2")
cad=${3:-}
here=$(dirname "$(realpath "$0")")
shrec="$here/../target/release/shrec"
mkdir -p "$out"
export BLENDER_USER_SCRIPTS="$out/user/scripts" BLENDER_USER_CONFIG="$out/user/config"
# Under Xvfb for the Workbench renders of the CAD mesh's results.
xvfb-run -a -s "-screen 0 1280x1024x24" \
  blender -b --factory-startup --python-exit-code 1 --python "$here/blender_compare.py" -- \
  "$build/blender/shrec_blender.zip" "$out" $cad --render >"$out/blender.log" 2>&1
name=$(basename "${cad:-box}" .off)
convert "$out/$name-shrec-remesh.png" "$out/$name-remesh-sharp.png" "$out/$name-volume-to-mesh.png" \
  +append "$out/$name-side-by-side.png"
python3 - "$out" "$shrec" <<'PY'
import json, subprocess, sys
out, shrec = sys.argv[1], sys.argv[2]
records = json.load(open(f"{out}/records.json"))
print("| input | method | triangles | oriented angle distance (deg) | triangles over 30 deg | degree != 2 (input) | closed and manifold | seconds |")
print("|---|---|---:|---:|---:|---:|:---:|---:|")
for r in records:
    ideal = f"{out}/{r['input']}-ideal.ply"
    e = json.loads(subprocess.run([shrec, "eval", r["ply"], "--ideal", ideal, "--json"],
                                  check=True, capture_output=True, text=True).stdout)
    i = json.loads(subprocess.run([shrec, "eval", ideal, "--json"],
                                  check=True, capture_output=True, text=True).stdout)
    ok = e["boundary_edges"] == 0 and e["non_manifold_edges"] == 0 and e["non_manifold_vertices"] == 0
    r.update(eval=e)
    print(f"| {r['input']} | {r['method']} | {e['triangles']} | {e['angle_distance_oriented_deg']:.2f} "
          f"| {e['triangles_over_30_deg']} | {e['sharp_vertices_degree_not_2']} ({i['sharp_vertices_degree_not_2']}) "
          f"| {'yes' if ok else 'no'} | {r['seconds']:.2f} |")
json.dump(records, open(f"{out}/records.json", "w"), indent=1)
PY
