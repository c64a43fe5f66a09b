"""The ctypes paths run under valgrind (tests/ffi/memcheck.sh): a small
extraction with and without gradients, a remesh, an error, a cancel and a
caught panic, each result freed."""

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1] / "rust_core" / "shrec-ffi" / "python"))

import shrec_ffi  # noqa: E402
from nrrd_min import read_nrrd, read_ply  # noqa: E402

data = Path(os.environ["SHREC_FFI_DATA"])
lib = shrec_ffi.Library(os.environ["SHREC_FFI_LIB"])
volume, spacing, header = read_nrrd(data / "small.nrrd")
gradients, _, _ = read_nrrd(data / "small-grad.nrrd")
iso = float(header["shrec_isovalue"])
mesh = lib.extract(volume, spacing=spacing, gradients=gradients, options={"isovalue": iso})
print(mesh)
print(lib.extract(volume, spacing=spacing, options={"isovalue": iso, "method": "dc"}))
positions, triangles, _ = read_ply(data / "small-cli.ply")
print(lib.remesh(positions, triangles, options={"cubes": 24}))
for options, progress in (
    ({"isovalue": 1e9}, None),
    ({"isovalue": iso}, lambda stage, fraction: False),
    ({"isovalue": iso, "debug_panic_at_stage": "selection"}, None),
):
    try:
        lib.extract(volume, spacing=spacing, gradients=gradients, options=options,
                    progress=progress)
        sys.exit("expected an error")
    except shrec_ffi.ShrecError as e:
        print(f"status {e.status}: {e.message}")
