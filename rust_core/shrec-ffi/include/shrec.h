/*
 * shrec.h: the C interface of shrec, sharp isosurface extraction
 * (libshrec_ffi.so for ctypes and C programs, libshrec_ffi.a to link).
 *
 * Every function returns a status (SHREC_STATUS_*). On failure, the
 * message (the core's own, naming the problem and the value) is returned by
 * shrec_last_error() on the same thread. No call ever lets a panic or an
 * exception out; a bug inside shrec is reported as SHREC_STATUS_PANIC and
 * leaves the process healthy.
 *
 * Buffers are borrowed: they are read during the call only and never kept.
 * Results live behind an opaque handle; copy them out with the
 * shrec_result_copy_* functions into buffers you own, then free the handle
 * with shrec_result_free().
 */
#ifndef SHREC_H
#define SHREC_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Raised when the functions below change in a way a caller would notice. */
#define SHREC_ABI_VERSION 1

enum shrec_status {
  SHREC_STATUS_OK = 0,
  SHREC_STATUS_ERROR = 1,            /* input or parameters refused, or the core failed */
  SHREC_STATUS_CANCELLED = 2,        /* the progress callback asked to stop */
  SHREC_STATUS_PANIC = 3,            /* a bug in shrec, caught */
  SHREC_STATUS_INVALID_ARGUMENT = 4  /* null pointer, wrong size, bad enum value */
};

enum shrec_scalar_type {
  SHREC_SCALAR_U8 = 0,
  SHREC_SCALAR_I16 = 1,
  SHREC_SCALAR_U16 = 2,
  SHREC_SCALAR_I32 = 3,
  SHREC_SCALAR_F32 = 4,
  SHREC_SCALAR_F64 = 5
};

/* Feature kind of an output vertex. */
enum shrec_feature_kind {
  SHREC_FEATURE_SMOOTH = 0,
  SHREC_FEATURE_EDGE = 1,
  SHREC_FEATURE_CORNER = 2
};

typedef struct shrec_result shrec_result;

/*
 * Called with the stage's name and the fraction done (0 to 1), always on the
 * thread that made the call, at least every 20 ms while the run lasts (the
 * last report again inside a long stage). Return 0 to go on, anything else
 * to cancel: the call then returns SHREC_STATUS_CANCELLED at once. The run
 * itself goes on a worker thread of the library; after a cancel it ends at
 * its next stage boundary, in the background, having already let go of
 * every buffer of the caller's. Do not unload the library while one runs.
 */
typedef int (*shrec_progress_fn)(void *user_data, const char *stage, double fraction);

uint32_t shrec_abi_version(void);
const char *shrec_version(void);

/* The message of the last failed call on this thread ("" after a success);
 * valid until the next call into this library on this thread. */
const char *shrec_last_error(void);

/*
 * Extract the isosurface of a volume.
 *
 * scalars:        scalar_count samples of scalar_type, x fastest, then y, z;
 *                 scalar_count must equal dims[0] * dims[1] * dims[2]. Any
 *                 alignment; host byte order.
 * dims:           vertices along x, y, z (at least 2 each).
 * spacing:        vertex spacing along x, y, z (positive).
 * origin:         position of the first vertex.
 * gradients:      NULL (gradient_count 0), or 3 floats per vertex: exact
 *                 gradients, used with the 3x3x3 neighbourhood.
 * options_json:   NULL or a JSON object, every field optional:
 *                 "isovalue" (default: the middle of the data range),
 *                 "method" ("shrec", "dc", "mergesharp", "mc", "dualmc"),
 *                 "gradients" ("auto": the array when given else "reliable";
 *                 "input", "reliable", "central"), "neighbourhood" (3, 5, 7,
 *                 9), "singular_value_threshold", "inside" ("auto",
 *                 "below", "above"), "params" (any field of the core's
 *                 parameters, nested as the core's Params; misspelt
 *                 names are an error), "piece" (the volume is vertex
 *                 layers first_layer.. of a grid of whole_layers layers,
 *                 and only the triangles owned by its cube layers
 *                 core[0]..core[1] are wanted: {"whole_layers": N,
 *                 "first_layer": z0, "core": [zb, ze]}; needs "isovalue"
 *                 and "inside" "below" or "above"; pieces of consecutive
 *                 cores with enough ghost layers, 16 or more, put together
 *                 give the whole grid's triangles).
 * progress:       NULL or a callback; user_data is passed to it.
 * out:            receives the result handle (NULL on failure).
 */
int shrec_extract(const void *scalars, size_t scalar_count, int scalar_type,
                  const size_t dims[3], const double spacing[3], const double origin[3],
                  const float *gradients, size_t gradient_count,
                  const char *options_json,
                  shrec_progress_fn progress, void *user_data,
                  shrec_result **out);

/*
 * Extract the isosurface of a NRRD file (any sample type; raw or gzip
 * data; attached or detached header), read by shrec itself, with
 * gradients from a second NRRD file (sizes 3 X Y Z) when gradient_path is
 * not NULL. Options as for shrec_extract; the isovalue defaults to the one
 * the file records (shrec_isovalue:=, written by `shrec gen`), else the
 * middle of the data range. Positions are in the file's space (spacings,
 * space origin).
 */
int shrec_extract_file(const char *path, const char *gradient_path, const char *options_json,
                       shrec_progress_fn progress, void *user_data, shrec_result **out);

/*
 * Rebuild a triangle mesh through its signed distance with sharp features
 * kept (what `shrec remesh` does): closed and manifold whatever the input.
 *
 * positions:      position_count floats, 3 per vertex.
 * triangles:      index_count vertex indices, 3 per triangle.
 * options_json:   NULL or a JSON object: "cubes" (along the longest side,
 *                 default 200) or "voxel_size", "method", "band_cubes",
 *                 "params".
 */
int shrec_remesh(const float *positions, size_t position_count,
                 const uint32_t *triangles, size_t index_count,
                 const char *options_json,
                 shrec_progress_fn progress, void *user_data,
                 shrec_result **out);

size_t shrec_result_vertex_count(const shrec_result *r);
size_t shrec_result_triangle_count(const shrec_result *r);

/* Copy into a buffer of len elements: 3 floats per vertex, 3 indices per
 * triangle (counter-clockwise seen from outside), 1 byte per vertex. A
 * buffer smaller than the data is refused with SHREC_STATUS_INVALID_ARGUMENT. */
int shrec_result_copy_positions(const shrec_result *r, float *buffer, size_t len);
int shrec_result_copy_triangles(const shrec_result *r, uint32_t *buffer, size_t len);
int shrec_result_copy_feature_kinds(const shrec_result *r, uint8_t *buffer, size_t len);

/* The run's statistics as JSON. Copies at most len - 1 bytes and a NUL and
 * returns the full length without the NUL: call with len 0 for the size. */
size_t shrec_result_stats_json(const shrec_result *r, char *buffer, size_t len);

void shrec_result_free(shrec_result *r);

#ifdef __cplusplus
}
#endif

#endif /* SHREC_H */
