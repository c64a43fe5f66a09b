"""The least NRRD and PLY reading the FFI tests need: the raw files `shrec
gen` writes and the binary PLY `shrec extract` writes."""

import numpy as np

TYPES = {"float": np.float32, "double": np.float64, "ushort": np.uint16,
         "short": np.int16, "uchar": np.uint8, "int": np.int32}


def read_nrrd(path):
    """(array [z, y, x] or [z, y, x, 3], spacing (x, y, z), header dict)."""
    raw = open(path, "rb").read()
    end = raw.index(b"\n\n")
    header = {}
    for line in raw[:end].decode().splitlines()[1:]:
        if line.startswith("#"):
            continue
        key, _, value = line.partition(":=") if ":=" in line else line.partition(": ")
        header[key.strip()] = value.strip()
    assert header["encoding"] == "raw" and header.get("endian", "little") == "little"
    sizes = [int(s) for s in header["sizes"].split()]
    data = np.frombuffer(raw[end + 2:], dtype=TYPES[header["type"]])
    spacing = tuple(float(s) for s in header["spacings"].split()[-3:])
    return data.reshape(sizes[::-1]), spacing, header


def read_ply(path):
    """(positions (n, 3) float32, triangles (m, 3) uint32, kinds (n,) uint8)
    of a binary little-endian PLY with x y z float and an optional uchar."""
    raw = open(path, "rb").read()
    end = raw.index(b"end_header\n") + len(b"end_header\n")
    lines = raw[:end].decode().splitlines()
    nv = int(next(l for l in lines if l.startswith("element vertex")).split()[2])
    nf = int(next(l for l in lines if l.startswith("element face")).split()[2])
    props = [l.split()[-1] for l in lines if l.startswith("property") and "list" not in l]
    vertex = np.dtype([(p, "<f4") if p in "xyz" else (p, "u1") for p in props])
    v = np.frombuffer(raw, vertex, nv, end)
    positions = np.stack([v["x"], v["y"], v["z"]], axis=1)
    kinds = v[props[3]] if len(props) > 3 else np.zeros(nv, np.uint8)
    f = np.frombuffer(raw, np.dtype([("n", "u1"), ("i", "<u4", 3)]), nf, end + nv * vertex.itemsize)
    assert (f["n"] == 3).all()
    return positions, f["i"].astype(np.uint32), kinds
