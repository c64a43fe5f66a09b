"""The MeshLab plugin through meshlabserver (under xvfb-run, in the private
prefix the build makes), each filter run by an .mlx script on generated
inputs, against the command line on the same inputs."""
import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest


DATA = Path(os.environ["SHREC_FFI_DATA"])
PREFIX = Path(os.environ["SHREC_MESHLAB_PREFIX"])
CLI = os.environ["SHREC_CLI"]
CAD = Path(os.environ.get("SHREC_CGAL_MESHES", "/nonexistent")) / "fandisk.off"

METHOD = ('<Param type="RichEnum" value="0" name="method" enum_cardinality="4" '
          'enum_val0="SHREC (sharp)" enum_val1="Dual contouring" enum_val2="MergeSharp" '
          'enum_val3="Marching Cubes"/>\n'
          '<Param type="RichBool" value="true" name="colourByFeature"/>')


def script(tmp_path, name, params):
    path = tmp_path / "script.mlx"
    path.write_text(f'<!DOCTYPE FilterScript>\n<FilterScript>\n<filter name="{name}">\n'
                    f"{params}\n{METHOD}\n</filter>\n</FilterScript>\n")
    return path


def meshlabserver(tmp_path, mlx, out, mesh=None):
    command = ["xvfb-run", "-a", str(PREFIX / "bin" / "meshlabserver")]
    if mesh:
        command += ["-i", str(mesh)]
    command += ["-o", str(out), "-m", "vc", "vq", "-s", str(mlx)]
    r = subprocess.run(command, capture_output=True, text=True, timeout=600)
    return r.stdout + r.stderr


def ply_quality(path):
    """Vertex quality of a binary PLY written by MeshLab (x y z, colour, quality)."""
    raw = path.read_bytes()
    end = raw.index(b"end_header\n") + len(b"end_header\n")
    lines = raw[:end].decode().splitlines()
    nv = int(next(l for l in lines if l.startswith("element vertex")).split()[2])
    props = []
    for l in lines[lines.index(next(l for l in lines if l.startswith("element vertex"))) + 1:]:
        if not l.startswith("property"):
            break
        props.append((l.split()[2], {"float": "<f4", "uchar": "u1", "int": "<i4"}[l.split()[1]]))
    return np.frombuffer(raw, np.dtype(props), nv, end)["quality"]


def triangles_in(path):
    text = path.read_bytes()[:2000].decode(errors="replace")
    return int(next(l for l in text.splitlines() if l.startswith("element face")).split()[2])


def test_volume_file_filter(tmp_path):
    mlx = script(tmp_path, "Sharp Isosurface from Volume File (SHREC)", f"""
<Param type="RichOpenFile" value="{DATA / 'flange-ct.nrrd'}" name="volumeFile" exts_cardinality="2" exts_val0="*.nrrd" exts_val1="*.nhdr"/>
<Param type="RichBool" value="true" name="defaultIsovalue"/>
<Param type="RichFloat" value="0" name="isovalue"/>
<Param type="RichEnum" value="0" name="gradients" enum_cardinality="2" enum_val0="Reliable" enum_val1="Central differences"/>
<Param type="RichEnum" value="0" name="neighbourhood" enum_cardinality="5" enum_val0="Automatic (7)" enum_val1="3" enum_val2="5" enum_val3="7" enum_val4="9"/>""")
    out = tmp_path / "volume.ply"
    log = meshlabserver(tmp_path, mlx, out)
    expected = json.loads((DATA / "flange-ct-cli.json").read_text())["triangles"]
    assert out.exists(), log
    print(f"MeshLab volume filter: {triangles_in(out)} triangles; command line {expected}")
    assert triangles_in(out) == expected
    q = ply_quality(out)
    assert set(np.unique(q).tolist()) <= {0.0, 1.0, 2.0} and (q > 0).sum() > 100


@pytest.mark.parametrize("resolution", ["cubes", "voxel"])
def test_remesh_filter(tmp_path, resolution):
    source, cubes = (CAD, 100) if CAD.is_file() else (DATA / "small-cli.ply", 60)
    if resolution == "cubes":
        params = (f'<Param type="RichEnum" value="0" name="resolution" enum_cardinality="2" '
                  f'enum_val0="Cubes along the longest side" enum_val1="Voxel size"/>\n'
                  f'<Param type="RichInt" value="{cubes}" name="cubes"/>\n'
                  f'<Param type="RichAbsPerc" value="1" min="0" max="10" name="voxelSize"/>')
        cli_args = ["--cubes", str(cubes)]
    else:
        params = ('<Param type="RichEnum" value="1" name="resolution" enum_cardinality="2" '
                  'enum_val0="Cubes along the longest side" enum_val1="Voxel size"/>\n'
                  '<Param type="RichInt" value="200" name="cubes"/>\n'
                  '<Param type="RichAbsPerc" value="0.015625" min="0" max="10" name="voxelSize"/>')
        # A size a float holds exactly: MeshLab keeps parameters as floats.
        cli_args = ["--voxel-size", "0.015625"]
    mlx = script(tmp_path, "Sharp Remesh (SHREC)", params)
    out = tmp_path / "remesh.ply"
    log = meshlabserver(tmp_path, mlx, out, mesh=source)
    assert out.exists(), log
    stats = tmp_path / "cli.json"
    subprocess.run([CLI, "remesh", str(source), *cli_args, "-o", str(tmp_path / "cli.ply"),
                    "--stats-json", str(stats)], check=True, capture_output=True)
    expected = json.loads(stats.read_text())["extraction"]["triangles"]
    print(f"MeshLab remesh ({resolution}): {triangles_in(out)} triangles; command line {expected}")
    assert triangles_in(out) == expected


def test_a_missing_file_is_reported(tmp_path):
    mlx = script(tmp_path, "Sharp Isosurface from Volume File (SHREC)", f"""
<Param type="RichOpenFile" value="{tmp_path / 'missing.nrrd'}" name="volumeFile" exts_cardinality="1" exts_val0="*.nrrd"/>
<Param type="RichBool" value="true" name="defaultIsovalue"/>
<Param type="RichFloat" value="0" name="isovalue"/>
<Param type="RichEnum" value="0" name="gradients" enum_cardinality="2" enum_val0="Reliable" enum_val1="Central differences"/>
<Param type="RichEnum" value="0" name="neighbourhood" enum_cardinality="5" enum_val0="Automatic (7)" enum_val1="3" enum_val2="5" enum_val3="7" enum_val4="9"/>""")
    log = meshlabserver(tmp_path, mlx, tmp_path / "none.ply")
    assert f'SHREC: the volume file "{tmp_path / "missing.nrrd"}" does not exist' in log, log
    assert "Problem with filter: Sharp Isosurface from Volume File (SHREC)" in log


def volume_script(tmp_path, volume, default_isovalue=True, isovalue=0.0):
    return script(tmp_path, "Sharp Isosurface from Volume File (SHREC)", f"""
<Param type="RichOpenFile" value="{volume}" name="volumeFile" exts_cardinality="1" exts_val0="*.nrrd"/>
<Param type="RichBool" value="{'true' if default_isovalue else 'false'}" name="defaultIsovalue"/>
<Param type="RichFloat" value="{isovalue}" name="isovalue"/>
<Param type="RichEnum" value="0" name="gradients" enum_cardinality="2" enum_val0="Reliable" enum_val1="Central differences"/>
<Param type="RichEnum" value="0" name="neighbourhood" enum_cardinality="5" enum_val0="Automatic (7)" enum_val1="3" enum_val2="5" enum_val3="7" enum_val4="9"/>""")


def test_bad_volumes_are_reported_with_the_readers_and_the_cores_message(tmp_path):
    whole = (DATA / "flange-ct.nrrd").read_bytes()
    header_end = whole.index(b"\n\n") + 2
    cut = tmp_path / "cut.nrrd"
    cut.write_bytes(whole[:5000])
    log = meshlabserver(tmp_path, volume_script(tmp_path, cut), tmp_path / "none.ply")
    assert (f"SHREC: reading {cut}: NRRD data: expected {len(whole) - header_end} bytes of raw "
            f"data, found {5000 - header_end}: the data are truncated") in log, log
    assert not (tmp_path / "none.ply").exists()

    # The scan's samples are whole numbers, which the core prints without
    # a fraction.
    samples = np.frombuffer(whole[header_end:], "<f4").astype(int)
    log = meshlabserver(tmp_path, volume_script(tmp_path, DATA / "flange-ct.nrrd", False, 1e9),
                        tmp_path / "none.ply")
    assert (f"SHREC: isovalue 1000000000 is outside the data range "
            f"[{samples.min()}, {samples.max()}]: the isosurface is empty") in log, log


def test_a_mesh_without_faces_is_not_remeshed(tmp_path):
    points = tmp_path / "points.ply"
    points.write_text("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                      "property float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n")
    params = ('<Param type="RichEnum" value="0" name="resolution" enum_cardinality="2" '
              'enum_val0="Cubes along the longest side" enum_val1="Voxel size"/>\n'
              '<Param type="RichInt" value="20" name="cubes"/>\n'
              '<Param type="RichAbsPerc" value="1" min="0" max="10" name="voxelSize"/>')
    mlx = script(tmp_path, "Sharp Remesh (SHREC)", params)
    log = meshlabserver(tmp_path, mlx, tmp_path / "none.ply", mesh=points)
    assert "SHREC: the input mesh has no triangles" in log, log
