#!/usr/bin/env bash
# Volumes for the FFI tests, written by `shrec gen`, and what the command
# line makes of them (the counts the C, C++ and Python tests must match).
# usage: make_data.sh SHREC-BINARY DIR
set -euo pipefail
cli=$1
d=$2
mkdir -p "$d"
q() { "$cli" "$@" >/dev/null; }
# 16-bit CT-like flange, gradients computed from the scalars (C test).
q gen flange --seed 2 --ct -o "$d/flange-ct.nrrd"
q extract "$d/flange-ct.nrrd" -o "$d/flange-ct-cli.ply" --stats-json "$d/flange-ct-cli.json"
# A coarser one for the C test under valgrind.
q gen flange --seed 6 --ct --spacing 2 2 2 -o "$d/small-ct.nrrd"
q extract "$d/small-ct.nrrd" -o "$d/small-ct-cli.ply" --stats-json "$d/small-ct-cli.json"
# TwoCubes with exact gradients (C++ test), and a small one for valgrind.
q gen twocubes --seed 3 -o "$d/twocubes.nrrd" --grad-out "$d/twocubes-grad.nrrd"
q extract "$d/twocubes.nrrd" --grad "$d/twocubes-grad.nrrd" -o "$d/twocubes-cli.ply" --stats-json "$d/twocubes-cli.json"
q gen twocubes --seed 4 --spacing 2 2 2 -o "$d/small.nrrd" --grad-out "$d/small-grad.nrrd"
q extract "$d/small.nrrd" --grad "$d/small-grad.nrrd" -o "$d/small-cli.ply" --stats-json "$d/small-cli.json"
# Flange with exact gradients and anisotropic spacing (Python test), and its
# mesh remeshed at 60 cubes.
q gen flange --seed 5 --spacing 1 1 1.5 -o "$d/flange.nrrd" --grad-out "$d/flange-grad.nrrd"
q extract "$d/flange.nrrd" --grad "$d/flange-grad.nrrd" -o "$d/flange-cli.ply" --stats-json "$d/flange-cli.json"
q remesh "$d/small-cli.ply" --cubes 60 -o "$d/small-remesh-cli.ply" --stats-json "$d/small-remesh-cli.json"
echo "FFI test data in $d"
