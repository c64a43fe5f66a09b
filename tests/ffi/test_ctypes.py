"""Python (ctypes) tests of the C interface through shrec_ffi.py, against
what the command line made of the same files (tests/ffi/make_data.sh)."""

import json
import os
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parents[1] / "rust_core" / "shrec-ffi" / "python"))

import shrec_ffi  # noqa: E402
from nrrd_min import read_nrrd, read_ply  # noqa: E402

DATA = Path(os.environ["SHREC_FFI_DATA"])


@pytest.fixture(scope="module")
def lib():
    return shrec_ffi.Library(os.environ["SHREC_FFI_LIB"])


@pytest.fixture(scope="module")
def flange():
    volume, spacing, header = read_nrrd(DATA / "flange.nrrd")
    gradients, _, _ = read_nrrd(DATA / "flange-grad.nrrd")
    return volume, spacing, gradients, float(header["shrec_isovalue"])


def cli_stats(name):
    return json.loads((DATA / name).read_text())


def test_extract_equals_the_command_line(lib, flange):
    volume, spacing, gradients, iso = flange
    assert spacing == (1.0, 1.0, 1.5)
    seen = []
    mesh = lib.extract(volume, spacing=spacing, gradients=gradients,
                       options={"isovalue": iso}, progress=lambda s, f: seen.append((s, f)))
    expected = cli_stats("flange-cli.json")["triangles"]
    print(f"ctypes: {len(mesh.triangles)} triangles; command line: {expected}")
    assert len(mesh.triangles) == expected
    # Not only the count: the very mesh the command line wrote.
    positions, triangles, kinds = read_ply(DATA / "flange-cli.ply")
    assert np.array_equal(mesh.positions, positions)
    assert np.array_equal(mesh.triangles, triangles)
    assert np.array_equal(mesh.feature_kinds, kinds)
    assert mesh.stats["gradients"] == "input" and mesh.stats["neighbourhood"] == 3
    fractions = [f for _, f in seen]
    assert fractions == sorted(fractions) and fractions[-1] == 1.0
    assert "merging" in [s for s, _ in seen]


def test_every_scalar_type_gives_the_same_mesh(lib):
    # A ball of radius 6 in a 20^3 grid, as integers that every type holds.
    z, y, x = np.mgrid[0:20, 0:20, 0:20]
    d = np.round(10 * np.sqrt((x - 9.3) ** 2 + (y - 9.6) ** 2 + (z - 9.1) ** 2)).astype(np.int32)
    meshes = []
    for dtype in (np.uint8, np.int16, np.uint16, np.int32, np.float32, np.float64):
        m = lib.extract(d.astype(dtype), options={"isovalue": 60.5, "method": "mc"})
        meshes.append(m)
    assert len(meshes[0].triangles) > 100
    for m in meshes[1:]:
        assert np.array_equal(m.positions, meshes[0].positions)
        assert np.array_equal(m.triangles, meshes[0].triangles)


def test_default_isovalue_is_the_middle_of_the_range(lib, flange):
    volume, spacing, gradients, _ = flange
    mesh = lib.extract(volume, spacing=spacing, options={"method": "mc"})
    lo, hi = float(volume.min()), float(volume.max())
    assert mesh.stats["isovalue"] == pytest.approx((lo + hi) / 2)


def test_remesh_equals_the_command_line(lib):
    positions, triangles, _ = read_ply(DATA / "small-cli.ply")
    mesh = lib.remesh(positions, triangles, options={"cubes": 60})
    expected = cli_stats("small-remesh-cli.json")["extraction"]["triangles"]
    print(f"ctypes remesh: {len(mesh.triangles)} triangles; command line: {expected}")
    assert len(mesh.triangles) == expected
    p, t, k = read_ply(DATA / "small-remesh-cli.ply")
    assert np.array_equal(mesh.positions, p) and np.array_equal(mesh.triangles, t)
    assert int((mesh.feature_kinds == 2).sum()) == 20


def test_errors_carry_the_core_message(lib, flange):
    volume, spacing, gradients, iso = flange
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.extract(volume, spacing=(1, 0, 1))
    assert e.value.status == shrec_ffi.STATUS_ERROR
    assert e.value.message == "spacing along y is 0; it must be a positive finite number"
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.extract(volume, gradients=gradients[:-1], options={"isovalue": iso})
    assert e.value.status == shrec_ffi.STATUS_INVALID_ARGUMENT
    assert e.value.message.startswith("gradient array has")
    bad = volume.astype(np.float32)
    bad[3, 4, 5] = np.nan
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.extract(bad)
    assert e.value.message == "scalar value at vertex (5, 4, 3) is NaN; every scalar must be finite"
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.extract(volume, options={"isovalue": 1e9})
    assert "outside the data range" in e.value.message
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.remesh(np.zeros((3, 3), np.float32), np.array([[0, 1, 7]], np.uint32))
    assert e.value.message == ("triangle 0 of the input mesh refers to vertex 7, "
                               "but the mesh has 3 vertices")
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.remesh(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.uint32))
    assert e.value.message == "the input mesh has no triangles"


def test_null_pointers_are_refused(lib):
    import ctypes
    out = ctypes.POINTER(shrec_ffi._Result)()
    st = lib._lib.shrec_extract(None, 8, 4, None, None, None, None, 0, None,
                                shrec_ffi.PROGRESS_FN(), None, ctypes.byref(out))
    assert st == shrec_ffi.STATUS_INVALID_ARGUMENT
    assert lib.last_error() == "scalar array is a null pointer"
    assert not out
    assert lib._lib.shrec_result_triangle_count(None) == 0
    lib._lib.shrec_result_free(None)


def test_cancel_is_quick_and_distinct(lib, flange):
    volume, spacing, gradients, iso = flange
    asked = []

    def stop(stage, fraction):
        if stage == "vertex locations":
            asked.append(time.perf_counter())
            return False
        return True

    with pytest.raises(shrec_ffi.ShrecCancelled) as e:
        lib.extract(volume, spacing=spacing, gradients=gradients,
                    options={"isovalue": iso}, progress=stop)
    back = time.perf_counter()
    assert e.value.status == shrec_ffi.STATUS_CANCELLED and e.value.message == "cancelled"
    print(f"cancel returned {1e3 * (back - asked[0]):.1f} ms after the callback asked")


def test_callback_exception_cancels_and_is_raised(lib, flange):
    volume, spacing, gradients, iso = flange

    def broken(stage, fraction):
        raise KeyError("from the host")

    with pytest.raises(KeyError):
        lib.extract(volume, spacing=spacing, gradients=gradients,
                    options={"isovalue": iso}, progress=broken)


def test_panic_is_caught_and_the_library_keeps_working(lib, flange):
    volume, spacing, gradients, iso = flange
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.extract(volume, spacing=spacing, gradients=gradients,
                    options={"isovalue": iso, "debug_panic_at_stage": "vertex locations"})
    assert e.value.status == shrec_ffi.STATUS_PANIC
    assert 'deliberate panic at stage "vertex locations"' in e.value.message
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.remesh(*read_ply(DATA / "small-cli.ply")[:2],
                   options={"cubes": 30, "debug_panic_at_stage": "distance field"})
    assert e.value.status == shrec_ffi.STATUS_PANIC
    mesh = lib.extract(volume, spacing=spacing, gradients=gradients, options={"isovalue": iso})
    assert len(mesh.triangles) == cli_stats("flange-cli.json")["triangles"]


def test_errors_are_per_thread(lib, flange):
    volume, spacing, gradients, iso = flange
    messages = {}

    def fail():
        try:
            lib.extract(volume, spacing=(0, 1, 1))
        except shrec_ffi.ShrecError as e:
            messages["worker"] = e.message

    t = threading.Thread(target=fail)
    t.start()
    t.join()
    lib.extract(volume, spacing=spacing, gradients=gradients, options={"isovalue": iso, "method": "mc"})
    assert messages["worker"] == "spacing along x is 0; it must be a positive finite number"
    assert lib.last_error() == ""


def test_extract_file_reads_the_nrrd_itself(lib):
    mesh = lib.extract_file(DATA / "flange.nrrd", DATA / "flange-grad.nrrd")
    positions, triangles, _ = read_ply(DATA / "flange-cli.ply")
    assert np.array_equal(mesh.positions, positions)
    assert np.array_equal(mesh.triangles, triangles)
    with pytest.raises(shrec_ffi.ShrecError) as e:
        lib.extract_file(DATA / "no-such-file.nrrd")
    assert e.value.message.startswith("reading ") and "no-such-file.nrrd" in e.value.message
