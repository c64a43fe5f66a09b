/* C test of shrec.h: extract a CT-like 16-bit volume written by
 * `shrec gen --ct` and compare with what `shrec extract` made of the same
 * file (triangle count), then the error paths: null pointers, wrong sizes,
 * a bad enum, a cancelled run, a deliberate panic, and that the library
 * still works after each.
 *
 * usage: test_c CT.nrrd CLI-STATS.json */
#include "shrec.h"
#include "nrrd_min.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static int failures = 0;
#define CHECK(cond, ...)                                  \
  do {                                                    \
    if (!(cond)) {                                        \
      fprintf(stderr, "FAIL %s:%d: ", __FILE__, __LINE__); \
      fprintf(stderr, __VA_ARGS__);                       \
      fprintf(stderr, "\n");                              \
      failures++;                                         \
    }                                                     \
  } while (0)

static double now(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

typedef struct {
  int calls;
  int cancel_at;
  double cancelled_at;
  double last_fraction;
  int went_back;
} progress_state;

static int on_progress(void *user, const char *stage, double fraction) {
  progress_state *s = (progress_state *)user;
  (void)stage;
  if (fraction < s->last_fraction) s->went_back = 1;
  s->last_fraction = fraction;
  s->calls++;
  if (s->cancel_at && s->calls == s->cancel_at) {
    s->cancelled_at = now();
    return 1;
  }
  return 0;
}

int main(int argc, char **argv) {
  test_nrrd vol;
  size_t dims[3];
  double spacing[3];
  const double origin[3] = {0, 0, 0};
  int type, st;
  long expected;
  shrec_result *r = NULL;
  char options[256];
  size_t n, nv, nt;

  if (argc != 3) {
    fprintf(stderr, "usage: test_c CT.nrrd CLI-STATS.json\n");
    return 2;
  }
  CHECK(shrec_abi_version() == SHREC_ABI_VERSION, "abi version %u", shrec_abi_version());
  CHECK(test_nrrd_read(argv[1], &vol) == 0 && vol.dimension == 3 && vol.has_isovalue,
        "reading %s", argv[1]);
  if (failures) return 1;
  memcpy(dims, vol.sizes, sizeof dims);
  memcpy(spacing, vol.spacings, sizeof spacing);
  type = !strcmp(vol.type, "ushort")  ? SHREC_SCALAR_U16
         : !strcmp(vol.type, "short") ? SHREC_SCALAR_I16
         : !strcmp(vol.type, "float") ? SHREC_SCALAR_F32
                                      : -1;
  CHECK(type >= 0, "sample type %s", vol.type);
  n = dims[0] * dims[1] * dims[2];
  expected = test_cli_triangles(argv[2], "\"triangles\":");
  CHECK(expected > 0, "no triangle count in %s", argv[2]);

  /* The run the command line made: reliable gradients from the scalars. */
  snprintf(options, sizeof options, "{\"isovalue\": %.17g, \"gradients\": \"reliable\"}",
           vol.isovalue);
  {
    progress_state ps = {0};
    st = shrec_extract(vol.data, n, type, dims, spacing, origin, NULL, 0, options, on_progress,
                       &ps, &r);
    CHECK(st == SHREC_STATUS_OK, "extract: status %d: %s", st, shrec_last_error());
    CHECK(ps.calls > 3 && !ps.went_back, "progress: %d calls, went back %d", ps.calls,
          ps.went_back);
    CHECK(ps.last_fraction == 1.0, "last fraction %g", ps.last_fraction);
  }
  nv = shrec_result_vertex_count(r);
  nt = shrec_result_triangle_count(r);
  printf("C API: %zu vertices, %zu triangles; command line: %ld triangles\n", nv, nt, expected);
  CHECK((long)nt == expected, "triangles %zu, command line %ld", nt, expected);
  {
    float *pos = malloc(3 * nv * sizeof *pos);
    uint32_t *tri = malloc(3 * nt * sizeof *tri);
    uint8_t *kinds = malloc(nv);
    size_t i, sharp = 0, need;
    char *stats;
    CHECK(shrec_result_copy_positions(r, pos, 3 * nv) == SHREC_STATUS_OK, "positions");
    CHECK(shrec_result_copy_triangles(r, tri, 3 * nt) == SHREC_STATUS_OK, "triangles");
    CHECK(shrec_result_copy_feature_kinds(r, kinds, nv) == SHREC_STATUS_OK, "kinds");
    for (i = 0; i < 3 * nt; i++) CHECK(tri[i] < nv, "index %u out of range", tri[i]);
    for (i = 0; i < nv; i++) sharp += kinds[i] != SHREC_FEATURE_SMOOTH;
    CHECK(sharp > 100, "only %zu edge or corner vertices on a flange", sharp);
    printf("edge and corner vertices: %zu\n", sharp);
    /* Too small a buffer is refused with a message, nothing written. */
    st = shrec_result_copy_positions(r, pos, 3 * nv - 1);
    CHECK(st == SHREC_STATUS_INVALID_ARGUMENT, "short buffer: status %d", st);
    CHECK(strstr(shrec_last_error(), "position buffer holds") != NULL, "message: %s",
          shrec_last_error());
    need = shrec_result_stats_json(r, NULL, 0);
    stats = malloc(need + 1);
    CHECK(shrec_result_stats_json(r, stats, need + 1) == need, "stats length");
    CHECK(strstr(stats, "\"extraction\"") != NULL, "stats: %s", stats);
    free(stats);
    free(pos);
    free(tri);
    free(kinds);
  }
  shrec_result_free(r);

  /* Bad input: each refused with its message, the result handle NULL. */
  r = (shrec_result *)&failures;
  st = shrec_extract(NULL, n, type, dims, spacing, origin, NULL, 0, NULL, NULL, NULL, &r);
  CHECK(st == SHREC_STATUS_INVALID_ARGUMENT && r == NULL, "null scalars: %d", st);
  CHECK(!strcmp(shrec_last_error(), "scalar array is a null pointer"), "%s", shrec_last_error());
  st = shrec_extract(vol.data, n - 1, type, dims, spacing, origin, NULL, 0, NULL, NULL, NULL, &r);
  CHECK(st == SHREC_STATUS_INVALID_ARGUMENT, "wrong size: %d", st);
  printf("wrong size: %s\n", shrec_last_error());
  CHECK(strstr(shrec_last_error(), "scalar array has") != NULL, "%s", shrec_last_error());
  st = shrec_extract(vol.data, n, 9, dims, spacing, origin, NULL, 0, NULL, NULL, NULL, &r);
  CHECK(st == SHREC_STATUS_INVALID_ARGUMENT, "bad type: %d", st);
  st = shrec_extract(vol.data, n, type, NULL, spacing, origin, NULL, 0, NULL, NULL, NULL, &r);
  CHECK(st == SHREC_STATUS_INVALID_ARGUMENT && !strcmp(shrec_last_error(), "dims is a null pointer"),
        "null dims: %d %s", st, shrec_last_error());
  st = shrec_extract(vol.data, n, type, dims, spacing, origin, NULL, 0, NULL, NULL, NULL, NULL);
  CHECK(st == SHREC_STATUS_INVALID_ARGUMENT, "null out: %d", st);
  {
    const double zero[3] = {1, 0, 1};
    st = shrec_extract(vol.data, n, type, dims, zero, origin, NULL, 0, NULL, NULL, NULL, &r);
    CHECK(st == SHREC_STATUS_ERROR &&
              !strcmp(shrec_last_error(), "spacing along y is 0; it must be a positive finite number"),
          "zero spacing: %d %s", st, shrec_last_error());
  }
  {
    const double negative[3] = {-1, 1, 1};
    st = shrec_extract(vol.data, n, type, dims, negative, origin, NULL, 0, NULL, NULL, NULL, &r);
    CHECK(st == SHREC_STATUS_ERROR &&
              !strcmp(shrec_last_error(), "spacing along x is -1; it must be a positive finite number"),
          "negative spacing: %d %s", st, shrec_last_error());
  }
  {
    /* dims whose product overflows: refused before anything is read. */
    const size_t huge[3] = {(size_t)1 << 22, (size_t)1 << 22, (size_t)1 << 22};
    st = shrec_extract(vol.data, n, type, huge, spacing, origin, NULL, 0, NULL, NULL, NULL, &r);
    printf("overflowing dims: %s\n", shrec_last_error());
    CHECK(st != SHREC_STATUS_OK && r == NULL &&
              !strcmp(shrec_last_error(), "grid dimensions [4194304, 4194304, 4194304] overflow the "
                                          "addressable number of vertices"),
          "overflowing dims: %d %s", st, shrec_last_error());
  }
  st = shrec_extract(vol.data, n, 9, dims, spacing, origin, NULL, 0, NULL, NULL, NULL, &r);
  CHECK(!strcmp(shrec_last_error(), "scalar type 9 is not one of 0 (u8), 1 (i16), 2 (u16), 3 (i32), "
                                    "4 (f32), 5 (f64)"),
        "bad type message: %s", shrec_last_error());
  {
    /* Gradients the caller gives that are all zero: the wrong array, refused. */
    float *zeros = calloc(3 * n, sizeof *zeros);
    CHECK(zeros != NULL, "allocating %zu gradients", 3 * n);
    st = shrec_extract(vol.data, n, type, dims, spacing, origin, zeros, 3 * n, NULL, NULL, NULL,
                       &r);
    CHECK(st == SHREC_STATUS_ERROR && r == NULL &&
              !strcmp(shrec_last_error(),
                      "every gradient vector is zero or not finite, so none gives a direction: "
                      "give the gradients of these scalars, or have them computed from the "
                      "scalars (reliable or central)"),
          "zero gradients: %d %s", st, shrec_last_error());
    free(zeros);
  }
  {
    /* The remesher: a mesh with no triangles, and one with a NaN. */
    const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const float q[9] = {0, 0, 0, 1, NAN, 0, 0, 1, 0};
    const uint32_t t[3] = {0, 1, 2};
    st = shrec_remesh(p, 9, t, 0, NULL, NULL, NULL, &r);
    CHECK(st != SHREC_STATUS_OK && r == NULL &&
              !strcmp(shrec_last_error(), "the input mesh has no triangles"),
          "remesh without triangles: %d %s", st, shrec_last_error());
    st = shrec_remesh(q, 9, t, 3, NULL, NULL, NULL, &r);
    CHECK(st != SHREC_STATUS_OK && r == NULL &&
              !strcmp(shrec_last_error(),
                      "vertex 1 of the input mesh has a non-finite coordinate NaN"),
          "remesh with NaN: %d %s", st, shrec_last_error());
  }
  st = shrec_extract(vol.data, n, type, dims, spacing, origin, NULL, 0, "{\"isovalue\": 1e9}",
                     NULL, NULL, &r);
  CHECK(st == SHREC_STATUS_ERROR && strstr(shrec_last_error(), "outside the data range"),
        "isovalue: %d %s", st, shrec_last_error());
  st = shrec_extract(vol.data, n, type, dims, spacing, origin, NULL, 0, "{\"method\": 3",
                     NULL, NULL, &r);
  CHECK(st == SHREC_STATUS_ERROR && !strncmp(shrec_last_error(), "options JSON:", 13),
        "bad json: %d %s", st, shrec_last_error());

  /* Cancel at the second report: a distinct status, soon. */
  {
    progress_state ps = {0};
    double back;
    ps.cancel_at = 2;
    st = shrec_extract(vol.data, n, type, dims, spacing, origin, NULL, 0, options, on_progress,
                       &ps, &r);
    back = now();
    CHECK(st == SHREC_STATUS_CANCELLED && r == NULL, "cancel: status %d", st);
    CHECK(!strcmp(shrec_last_error(), "cancelled"), "cancel message %s", shrec_last_error());
    printf("cancel: returned %.1f ms after the callback asked\n", 1e3 * (back - ps.cancelled_at));
  }

  /* A panic deep in the core's stack comes back as a status. */
  st = shrec_extract(vol.data, n, type, dims, spacing, origin, NULL, 0,
                     "{\"debug_panic_at_stage\": \"selection\"}", NULL, NULL, &r);
  CHECK(st == SHREC_STATUS_PANIC && r == NULL, "panic: status %d", st);
  CHECK(strstr(shrec_last_error(), "deliberate panic at stage \"selection\"") != NULL, "%s",
        shrec_last_error());

  /* And the library still works, with the same result as before. */
  st = shrec_extract(vol.data, n, type, dims, spacing, origin, NULL, 0, options, NULL, NULL, &r);
  CHECK(st == SHREC_STATUS_OK && (long)shrec_result_triangle_count(r) == expected,
        "after the errors: %d", st);
  CHECK(!strcmp(shrec_last_error(), ""), "error cleared: %s", shrec_last_error());
  shrec_result_free(r);
  shrec_result_free(NULL);
  free(vol.data);
  if (failures) {
    fprintf(stderr, "%d checks failed\n", failures);
    return 1;
  }
  printf("all C checks passed\n");
  return 0;
}
