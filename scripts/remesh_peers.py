#!/usr/bin/env python3
"""Remeshes meshes with Blender's Remesh modifier (SHARP and VOXEL) and with
`shrec remesh` (methods shrec, dc, mc), measures every result with
`shrec eval` against the input, writes the records as JSON and prints a
Markdown table.

    python3 scripts/remesh_peers.py --cgal /tmp/cgal/data/meshes --json peers.json
    python3 scripts/remesh_peers.py a.off b.off --cubes 100 --out /tmp/peers

The CGAL meshes come from Debian's libcgal-dev:
    mkdir -p /tmp/cgal && tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C /tmp/cgal data/meshes

One resolution drives both peers: `shrec remesh --cubes N` and Blender's
VOXEL mode with voxel size L/N, L the longest side of the input's bounding
box. Blender's SHARP mode cannot match N: its octree has 2^depth cells
across the longest side divided by the modifier's scale 0.9 (depth 8: the
mesh spans about 230 cells), so it runs at a fixed --octree-depth.

A failing command (a missing binary, a crash, a timeout) is recorded with
its error text and the next one runs: `shrec remesh` is young.
Only the standard library is used.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

CGAL_MESHES = ("fandisk anchor joint blade rotor turbine pinion couplingdown part spool "
               "cross dragknob itemb oblong tripod").split()
BLENDER_METHODS = ("blender-sharp", "blender-voxel")
SHREC_METHODS = ("shrec", "dc", "mc")
METHODS = BLENDER_METHODS + SHREC_METHODS
# The metrics the table shows or derives from; others are kept in the JSON.
EXPECTED_METRICS = ("triangles", "angle_distance_oriented_deg", "triangles_over_30_deg",
                    "sharp_vertices_degree_not_2", "non_manifold_edges",
                    "non_manifold_vertices", "boundary_edges", "orientation_errors",
                    "degenerate_triangles")
SCRIPTS = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SHREC = os.path.normpath(os.path.join(SCRIPTS, "..", "target", "release", "shrec"))
# Enough characters of stderr to show an error without flooding the JSON.
ERROR_TAIL = 2000


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("meshes", nargs="*", help="input meshes (.off)")
    p.add_argument("--cgal", metavar="DIR",
                   help="also run the CAD meshes of CGAL's data set, DIR/NAME.off")
    p.add_argument("--cubes", type=int, default=200,
                   help="cubes along the longest side of the bounding box (default 200)")
    p.add_argument("--octree-depth", type=int, default=8,
                   help="Blender SHARP octree depth (default 8)")
    p.add_argument("--methods", default=",".join(METHODS),
                   help=f"comma-separated subset of {','.join(METHODS)}")
    p.add_argument("--out", default="/tmp/remesh-peers", help="folder of the output meshes")
    p.add_argument("--json", metavar="FILE", help="write the records here")
    p.add_argument("--shrec", default=DEFAULT_SHREC,
                   help="the shrec binary (default target/release/shrec of this repository)")
    p.add_argument("--blender", default="/usr/bin/blender")
    p.add_argument("--timeout", type=float, default=900.0,
                   help="seconds allowed to each command (default 900)")
    a = p.parse_args(argv)
    a.methods = [m for m in a.methods.split(",") if m]
    unknown = [m for m in a.methods if m not in METHODS]
    if unknown:
        p.error(f"unknown methods {unknown}; choose among {list(METHODS)}")
    if a.cgal:
        a.meshes += [os.path.join(a.cgal, name + ".off") for name in CGAL_MESHES]
    if not a.meshes:
        p.error("no meshes: give .off files or --cgal DIR")
    for m in a.meshes:
        if not m.lower().endswith(".off"):
            p.error(f"{m}: expected an .off mesh (its bounding box sets the voxel size)")
        if not os.path.isfile(m):
            p.error(f"{m}: no such file")
    if a.cubes < 1 or a.octree_depth < 1:
        p.error("--cubes and --octree-depth must be positive")
    return a


def longest_side(path):
    """The longest side of the bounding box of an ASCII OFF file's vertices."""
    with open(path, encoding="utf-8", errors="replace") as f:
        lines = (line.split("#", 1)[0].split() for line in f)
        lines = [t for t in lines if t]
    try:
        if not lines[0][0].endswith("OFF"):
            raise ValueError("no OFF header")
        # The counts are on the header line or the next one.
        counts, first = (lines[0][1:], 1) if len(lines[0]) > 1 else (lines[1], 2)
        nv = int(counts[0])
        # Values after x y z (COFF colours, NOFF normals) are ignored.
        points = [[float(x) for x in t[:3]] for t in lines[first:first + nv]]
        if nv == 0 or len(points) < nv or any(len(q) < 3 for q in points):
            raise ValueError(f"expected {nv} vertices of 3 coordinates")
    except (IndexError, ValueError) as e:
        raise ValueError(f"{path}: not a readable ASCII OFF file ({e})") from None
    return max(max(q[k] for q in points) - min(q[k] for q in points) for k in range(3))


def run(cmd, env, timeout):
    """Runs cmd; returns (stdout, error text or None, wall seconds)."""
    start = time.perf_counter()
    try:
        r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    except OSError as e:
        return "", f"cannot run {cmd[0]}: {e}", 0.0
    except subprocess.TimeoutExpired:
        return "", f"timed out after {timeout:g} s", time.perf_counter() - start
    seconds = time.perf_counter() - start
    if r.returncode != 0:
        # The first line of the text is the last line naming an error (clap
        # and blender_remesh.py both write one, followed by hints or by
        # Blender's chatter); the tail after it keeps the context.
        tail = (r.stderr.strip() or r.stdout.strip())[-ERROR_TAIL:]
        lines = tail.splitlines() or ["no output"]
        named = [line for line in lines if "error" in line.lower()]
        return r.stdout, f"exit status {r.returncode}: {(named or lines)[-1]}\n{tail}", seconds
    return r.stdout, None, seconds


def evaluate(a, env, mesh, ideal=None):
    """Returns (metrics dict or None, error text or None) of `shrec eval`."""
    cmd = [a.shrec, "eval", mesh, "--json"] + (["--ideal", ideal] if ideal else [])
    out, error, _ = run(cmd, env, a.timeout)
    if error:
        return None, error
    try:
        report = json.loads(out)
    except json.JSONDecodeError as e:
        return None, f"shrec eval printed no JSON ({e}): {out[-ERROR_TAIL:]}"
    # The metrics sit in a "metrics" object; older builds print them at the top level.
    metrics = report.get("metrics", report) if isinstance(report, dict) else None
    if not isinstance(metrics, dict):
        return None, "shrec eval printed JSON without a metrics object"
    return metrics, None


def remesh_command(a, method, path, out, side):
    """Returns (command, parameter) of one method."""
    if method == "blender-sharp":
        mode, options, parameter = "SHARP", ["--octree-depth", str(a.octree_depth)], a.octree_depth
    elif method == "blender-voxel":
        parameter = side / a.cubes
        mode, options = "VOXEL", ["--voxel-size", repr(parameter)]
    else:
        return [a.shrec, "remesh", path, "-o", out, "--cubes", str(a.cubes),
                "--method", method], a.cubes
    # --python-exit-code makes an exception that escapes the script exit 1
    # too (Blender exits 0 after a script error otherwise).
    return [a.blender, "-b", "--factory-startup", "--python-exit-code", "1",
            "--python", os.path.join(SCRIPTS, "blender_remesh.py"), "--",
            path, out, "--mode", mode] + options, parameter


def blender_report(stdout):
    for line in stdout.splitlines():
        if line.startswith("REMESH_JSON "):
            return json.loads(line[len("REMESH_JSON "):])
    return None


def run_method(a, env, method, path, name, side, input_degree):
    out = os.path.join(a.out, f"{name}-{method}.ply")
    # A stale file from an earlier run must not be measured as this run's.
    if os.path.exists(out):
        os.remove(out)
    cmd, parameter = remesh_command(a, method, path, out, side)
    record = {"mesh": name, "input": path, "method": method,
              "tool": "blender" if method in BLENDER_METHODS else "shrec",
              "parameter": parameter, "output": out, "command": cmd,
              "input_sharp_vertices_degree_not_2": input_degree,
              "seconds": None, "wall_seconds": None, "error": None,
              "metrics": None, "eval_error": None}
    stdout, error, wall = run(cmd, env, a.timeout)
    record["wall_seconds"] = wall
    seconds = wall
    if method in BLENDER_METHODS and not error:
        report = blender_report(stdout)
        if report is None:
            error = "blender_remesh.py printed no REMESH_JSON line"
        else:
            record["blender"] = report
            seconds = report["seconds"]
    if not error and not os.path.isfile(out):
        error = f"{out} was not written"
    record["error"] = error
    if error is None:
        record["seconds"] = seconds
        record["metrics"], record["eval_error"] = evaluate(a, env, out, ideal=path)
    return record


def cell(value, digits=None):
    if value is None:
        return "-"
    return f"{value:.{digits}f}" if digits is not None else str(value)


def closed_and_manifold(m):
    counts = [m.get(k) for k in ("boundary_edges", "non_manifold_edges", "non_manifold_vertices")]
    if any(c is None for c in counts):
        return "?"
    return "yes" if all(c == 0 for c in counts) else "no"


def markdown(records, a):
    lines = [
        f"Resolution: {a.cubes} cubes along the longest side "
        f"(Blender VOXEL: voxel size L/{a.cubes}); Blender SHARP octree depth {a.octree_depth}.",
        "",
        "| mesh | method | triangles | oriented angle distance (deg) | triangles over 30 deg "
        "| degree != 2 vertices (input) | closed and manifold | seconds |",
        "|---|---|---:|---:|---:|---:|:---:|---:|",
    ]
    failures = []
    for r in records:
        m = r["metrics"] or {}
        # Without an evaluation, Blender's own count still fills the column.
        triangles = m.get("triangles", (r.get("blender") or {}).get("triangles"))
        degree = f"{cell(m.get('sharp_vertices_degree_not_2'))} " \
                 f"({cell(r['input_sharp_vertices_degree_not_2'])})"
        if r["error"] or r["eval_error"]:
            what = "remesh" if r["error"] else "eval"
            failures.append(f"- {r['mesh']} {r['method']} ({what}): "
                            f"{(r['error'] or r['eval_error']).splitlines()[0][:300]}")
        status = "failed" if r["error"] else closed_and_manifold(m) if m else "-"
        lines.append(f"| {r['mesh']} | {r['method']} | {cell(triangles)} "
                     f"| {cell(m.get('angle_distance_oriented_deg'), 2)} "
                     f"| {cell(m.get('triangles_over_30_deg'))} | {degree} | {status} "
                     f"| {cell(r['seconds'], 2)} |")
    lines += ["", "Seconds: Blender's modifier evaluation alone (start-up, import and export "
                  "excluded; the JSON has the wall time); shrec's whole command, reading and "
                  "writing included."]
    if failures:
        lines += ["", "Failures:"] + failures
    return "\n".join(lines)


def main(argv):
    a = parse_args(argv)
    # Read every input before the long runs so a bad file stops at once.
    try:
        sides = [longest_side(path) for path in a.meshes]
    except (OSError, ValueError) as e:
        sys.exit(f"remesh_peers: {e}")
    os.makedirs(a.out, exist_ok=True)
    records = []
    reported_keys = False
    # Empty user folders keep the user's Blender preferences and add-ons out.
    with tempfile.TemporaryDirectory(prefix="remesh-peers-blender-") as home:
        env = dict(os.environ)
        for var in ("BLENDER_USER_CONFIG", "BLENDER_USER_SCRIPTS"):
            env[var] = os.path.join(home, var.lower())
            os.makedirs(env[var])
        for path, side in zip(a.meshes, sides):
            name = os.path.splitext(os.path.basename(path))[0]
            input_metrics, error = evaluate(a, env, path)
            if error:
                print(f"{name}: input eval failed: {error.splitlines()[0]}", file=sys.stderr)
            input_degree = (input_metrics or {}).get("sharp_vertices_degree_not_2")
            for method in a.methods:
                print(f"{name}: {method} ...", file=sys.stderr, flush=True)
                r = run_method(a, env, method, path, name, side, input_degree)
                records.append(r)
                for e in (r["error"], r["eval_error"]):
                    if e:
                        print(f"  failed: {e.splitlines()[0][:300]}", file=sys.stderr)
                if r["metrics"] is not None:
                    if not reported_keys:
                        print(f"  shrec eval metrics: {sorted(r['metrics'])}", file=sys.stderr)
                        reported_keys = True
                    missing = [k for k in EXPECTED_METRICS if k not in r["metrics"]]
                    if missing:
                        print(f"  shrec eval lacks {missing}", file=sys.stderr)
    if a.json:
        settings = {"cubes": a.cubes, "octree_depth": a.octree_depth, "methods": a.methods,
                    "shrec": a.shrec, "blender": a.blender}
        with open(a.json, "w") as f:
            json.dump({"settings": settings, "records": records}, f, indent=2)
            f.write("\n")
    print(markdown(records, a))


if __name__ == "__main__":
    main(sys.argv[1:])
