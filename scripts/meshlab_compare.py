#!/usr/bin/env python3
"""Sharp Remesh (SHREC) against MeshLab's Uniform Mesh Resampling, both run
by meshlabserver on the same CAD meshes at the same cell size (the longest
side of the bounding box over 200), each result measured with `shrec eval
--ideal` against the input. Prints a Markdown table.

usage: meshlab_compare.py MESHLAB-PREFIX SHREC-BINARY OUTDIR MESH.off..."""
import json
import subprocess
import sys
from pathlib import Path

prefix, shrec, out = Path(sys.argv[1]), sys.argv[2], Path(sys.argv[3])
meshes = [Path(p) for p in sys.argv[4:]]
out.mkdir(parents=True, exist_ok=True)
CUBES = 200


def longest_side(off):
    words = off.read_text().split()
    nv = int(words[1])
    coords = [float(w) for w in words[4:4 + 3 * nv]]
    return max(max(coords[a::3]) - min(coords[a::3]) for a in range(3))


def run(mesh, name, params, ply):
    mlx = out / "script.mlx"
    mlx.write_text(f'<!DOCTYPE FilterScript>\n<FilterScript>\n<filter name="{name}">\n{params}\n'
                   "</filter>\n</FilterScript>\n")
    subprocess.run(["xvfb-run", "-a", str(prefix / "bin" / "meshlabserver"), "-i", str(mesh), "-o",
                    str(ply), "-s", str(mlx)], check=True, capture_output=True, timeout=900)


print("| mesh | method | triangles | oriented angle distance (deg) | triangles over 30 deg "
      "| degree != 2 (input) | closed and manifold |")
print("|---|---|---:|---:|---:|---:|:---:|")
for mesh in meshes:
    cell = longest_side(mesh) / CUBES
    runs = {
        "Sharp Remesh (SHREC)": (
            "Sharp Remesh (SHREC)",
            '<Param type="RichEnum" value="0" name="resolution" enum_cardinality="2" '
            'enum_val0="Cubes along the longest side" enum_val1="Voxel size"/>\n'
            f'<Param type="RichInt" value="{CUBES}" name="cubes"/>\n'
            f'<Param type="RichAbsPerc" value="{cell}" min="0" max="100" name="voxelSize"/>\n'
            '<Param type="RichEnum" value="0" name="method" enum_cardinality="4" enum_val0="SHREC (sharp)" '
            'enum_val1="Dual contouring" enum_val2="MergeSharp" enum_val3="Marching Cubes"/>\n'
            '<Param type="RichBool" value="false" name="colourByFeature"/>'),
        "Uniform Mesh Resampling": (
            "Uniform Mesh Resampling",
            f'<Param type="RichAbsPerc" value="{cell}" min="0" max="100" name="CellSize"/>\n'
            '<Param type="RichAbsPerc" value="0" min="-100" max="100" name="Offset"/>\n'
            '<Param type="RichBool" value="true" name="mergeCloseVert"/>\n'
            '<Param type="RichBool" value="false" name="discretize"/>\n'
            '<Param type="RichBool" value="false" name="multisample"/>\n'
            '<Param type="RichBool" value="false" name="absDist"/>'),
    }
    ideal = json.loads(subprocess.run([shrec, "eval", str(mesh), "--json"], check=True,
                                      capture_output=True, text=True).stdout)
    for label, (name, params) in runs.items():
        ply = out / f"{mesh.stem}-{label.split()[0].lower()}.ply"
        run(mesh, name, params, ply)
        e = json.loads(subprocess.run([shrec, "eval", str(ply), "--ideal", str(mesh), "--json"],
                                      check=True, capture_output=True, text=True).stdout)
        ok = e["boundary_edges"] == 0 and e["non_manifold_edges"] == 0 and e["non_manifold_vertices"] == 0
        print(f"| {mesh.stem} | {label} | {e['triangles']} | {e['angle_distance_oriented_deg']:.2f} "
              f"| {e['triangles_over_30_deg']} | {e['sharp_vertices_degree_not_2']} "
              f"({ideal['sharp_vertices_degree_not_2']}) | {'yes' if ok else 'no'} |", flush=True)
