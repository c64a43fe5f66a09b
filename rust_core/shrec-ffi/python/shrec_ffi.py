"""ctypes binding of shrec's C interface (shrec.h), with numpy arrays.

    lib = shrec_ffi.Library("/path/to/libshrec_ffi.so")
    mesh = lib.extract(volume, spacing=(1, 1, 1), options={"isovalue": 0.5})
    mesh.positions   # (n, 3) float32
    mesh.triangles   # (m, 3) uint32, counter-clockwise seen from outside
    mesh.feature_kinds  # (n,) uint8: 0 smooth, 1 edge, 2 corner
    mesh.stats       # dict

`volume` is a 3D numpy array indexed [z, y, x] (C order, x fastest) of
uint8, int16, uint16, int32, float32 or float64; it is read in place, not
copied. A failed run raises ShrecError (ShrecCancelled when the progress
callback asked to stop) with the core's message.
"""

import ctypes
import json

import numpy as np

ABI_VERSION = 1

STATUS_OK = 0
STATUS_ERROR = 1
STATUS_CANCELLED = 2
STATUS_PANIC = 3
STATUS_INVALID_ARGUMENT = 4

SCALAR_TYPES = {
    np.dtype(np.uint8): 0,
    np.dtype(np.int16): 1,
    np.dtype(np.uint16): 2,
    np.dtype(np.int32): 3,
    np.dtype(np.float32): 4,
    np.dtype(np.float64): 5,
}

PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_double)


class ShrecError(Exception):
    """A failed call: `status` (STATUS_*) and the core's message."""

    def __init__(self, status, message):
        super().__init__(message)
        self.status = status
        self.message = message


class ShrecCancelled(ShrecError):
    """The progress callback asked to stop."""


class Mesh:
    def __init__(self, positions, triangles, feature_kinds, stats):
        self.positions = positions
        self.triangles = triangles
        self.feature_kinds = feature_kinds
        self.stats = stats

    def __repr__(self):
        return f"Mesh({len(self.positions)} vertices, {len(self.triangles)} triangles)"


class _Result(ctypes.Structure):
    pass


_RESULT_P = ctypes.POINTER(_Result)
_SIZE3 = ctypes.c_size_t * 3
_DOUBLE3 = ctypes.c_double * 3


class Library:
    """The loaded cdylib. Calls may come from any thread; each call's
    error message is kept per thread by the library."""

    def __init__(self, path):
        self._lib = lib = ctypes.CDLL(str(path))
        lib.shrec_abi_version.restype = ctypes.c_uint32
        lib.shrec_abi_version.argtypes = []
        found = lib.shrec_abi_version()
        if found != ABI_VERSION:
            raise ShrecError(
                STATUS_ERROR,
                f"{path} has ABI version {found}; this binding needs {ABI_VERSION}",
            )
        lib.shrec_version.restype = ctypes.c_char_p
        lib.shrec_last_error.restype = ctypes.c_char_p
        lib.shrec_extract.restype = ctypes.c_int
        lib.shrec_extract.argtypes = [
            ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int,
            ctypes.POINTER(ctypes.c_size_t), ctypes.POINTER(ctypes.c_double),
            ctypes.POINTER(ctypes.c_double),
            ctypes.POINTER(ctypes.c_float), ctypes.c_size_t,
            ctypes.c_char_p, PROGRESS_FN, ctypes.c_void_p, ctypes.POINTER(_RESULT_P),
        ]
        lib.shrec_extract_file.restype = ctypes.c_int
        lib.shrec_extract_file.argtypes = [
            ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, PROGRESS_FN, ctypes.c_void_p,
            ctypes.POINTER(_RESULT_P),
        ]
        lib.shrec_remesh.restype = ctypes.c_int
        lib.shrec_remesh.argtypes = [
            ctypes.POINTER(ctypes.c_float), ctypes.c_size_t,
            ctypes.POINTER(ctypes.c_uint32), ctypes.c_size_t,
            ctypes.c_char_p, PROGRESS_FN, ctypes.c_void_p, ctypes.POINTER(_RESULT_P),
        ]
        for name in ("shrec_result_vertex_count", "shrec_result_triangle_count"):
            getattr(lib, name).restype = ctypes.c_size_t
            getattr(lib, name).argtypes = [_RESULT_P]
        for name, ctype in (
            ("shrec_result_copy_positions", ctypes.c_float),
            ("shrec_result_copy_triangles", ctypes.c_uint32),
            ("shrec_result_copy_feature_kinds", ctypes.c_uint8),
        ):
            getattr(lib, name).restype = ctypes.c_int
            getattr(lib, name).argtypes = [_RESULT_P, ctypes.POINTER(ctype), ctypes.c_size_t]
        lib.shrec_result_stats_json.restype = ctypes.c_size_t
        lib.shrec_result_stats_json.argtypes = [_RESULT_P, ctypes.c_char_p, ctypes.c_size_t]
        lib.shrec_result_free.restype = None
        lib.shrec_result_free.argtypes = [_RESULT_P]

    @property
    def version(self):
        return self._lib.shrec_version().decode()

    def last_error(self):
        return self._lib.shrec_last_error().decode("utf-8", "replace")

    def _fail(self, status):
        message = self.last_error()
        cls = ShrecCancelled if status == STATUS_CANCELLED else ShrecError
        raise cls(status, message)

    @staticmethod
    def _progress(progress):
        """A C callback for `progress(stage, fraction) -> bool` (False
        cancels); an exception in it cancels the run and is re-raised."""
        raised = []
        if progress is None:
            return PROGRESS_FN(), raised

        def call(_user, stage, fraction):
            try:
                return 0 if progress(stage.decode(), fraction) is not False else 1
            except BaseException as e:  # noqa: BLE001 - re-raised after the call
                raised.append(e)
                return 1

        return PROGRESS_FN(call), raised

    def _collect(self, status, result, raised):
        if raised:
            if result:
                self._lib.shrec_result_free(result)
            raise raised[0]
        if status != STATUS_OK:
            self._fail(status)
        try:
            nv = self._lib.shrec_result_vertex_count(result)
            nt = self._lib.shrec_result_triangle_count(result)
            positions = np.empty((nv, 3), np.float32)
            triangles = np.empty((nt, 3), np.uint32)
            kinds = np.empty(nv, np.uint8)
            for name, array, ctype in (
                ("shrec_result_copy_positions", positions, ctypes.c_float),
                ("shrec_result_copy_triangles", triangles, ctypes.c_uint32),
                ("shrec_result_copy_feature_kinds", kinds, ctypes.c_uint8),
            ):
                st = getattr(self._lib, name)(
                    result, array.ctypes.data_as(ctypes.POINTER(ctype)), array.size
                )
                if st != STATUS_OK:
                    self._fail(st)
            n = self._lib.shrec_result_stats_json(result, None, 0)
            text = ctypes.create_string_buffer(n + 1)
            self._lib.shrec_result_stats_json(result, text, n + 1)
            stats = json.loads(text.value.decode())
        finally:
            self._lib.shrec_result_free(result)
        return Mesh(positions, triangles, kinds, stats)

    def extract(self, volume, spacing=(1.0, 1.0, 1.0), origin=(0.0, 0.0, 0.0),
                gradients=None, options=None, progress=None):
        """Extract from `volume` ([z, y, x]); `gradients` an array of shape
        volume.shape + (3,) of float32 (x, y, z components) or None;
        `options` a dict as in shrec.h; `progress(stage, fraction)`."""
        volume = np.asarray(volume)
        if volume.ndim != 3:
            raise ShrecError(STATUS_INVALID_ARGUMENT,
                             f"volume has {volume.ndim} dimensions, expected 3 ([z, y, x])")
        if volume.dtype not in SCALAR_TYPES:
            raise ShrecError(STATUS_INVALID_ARGUMENT,
                             f"volume samples of type {volume.dtype} are not supported "
                             "(uint8, int16, uint16, int32, float32, float64)")
        volume = np.ascontiguousarray(volume)
        nz, ny, nx = volume.shape
        grad_p, grad_n = None, 0
        if gradients is not None:
            gradients = np.ascontiguousarray(gradients, dtype=np.float32)
            grad_p = gradients.ctypes.data_as(ctypes.POINTER(ctypes.c_float))
            grad_n = gradients.size
        callback, raised = self._progress(progress)
        result = _RESULT_P()
        status = self._lib.shrec_extract(
            volume.ctypes.data_as(ctypes.c_void_p), volume.size, SCALAR_TYPES[volume.dtype],
            _SIZE3(nx, ny, nz), _DOUBLE3(*spacing), _DOUBLE3(*origin),
            grad_p, grad_n, json.dumps(options or {}).encode(), callback, None,
            ctypes.byref(result),
        )
        return self._collect(status, result, raised)

    def extract_file(self, path, gradient_path=None, options=None, progress=None):
        """Extract from a NRRD file read by shrec itself (and its gradients
        from a second NRRD file); positions in the file's space."""
        callback, raised = self._progress(progress)
        result = _RESULT_P()
        status = self._lib.shrec_extract_file(
            str(path).encode(), str(gradient_path).encode() if gradient_path else None,
            json.dumps(options or {}).encode(), callback, None, ctypes.byref(result),
        )
        return self._collect(status, result, raised)

    def remesh(self, positions, triangles, options=None, progress=None):
        """Rebuild the mesh of `positions` ((n, 3) floats) and `triangles`
        ((m, 3) indices); `options` e.g. {"cubes": 200}."""
        positions = np.ascontiguousarray(positions, dtype=np.float32)
        triangles = np.ascontiguousarray(triangles, dtype=np.uint32)
        callback, raised = self._progress(progress)
        result = _RESULT_P()
        status = self._lib.shrec_remesh(
            positions.ctypes.data_as(ctypes.POINTER(ctypes.c_float)), positions.size,
            triangles.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32)), triangles.size,
            json.dumps(options or {}).encode(), callback, None, ctypes.byref(result),
        )
        return self._collect(status, result, raised)
