/* The least NRRD reading the FFI tests need: the raw, little-endian,
 * attached-header files `shrec gen` writes. Not a general reader: the
 * point of the tests is that the host's own buffer reaches the core. */
#ifndef SHREC_TEST_NRRD_MIN_H
#define SHREC_TEST_NRRD_MIN_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
  char type[32];
  size_t sizes[4];
  double spacings[4];
  int dimension;
  double isovalue;
  int has_isovalue;
  void *data;
  size_t bytes;
} test_nrrd;

/* Returns 0 on success. */
static int test_nrrd_read(const char *path, test_nrrd *n) {
  FILE *f = fopen(path, "rb");
  char line[512];
  memset(n, 0, sizeof *n);
  if (!f) return 1;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '\n') break;
    if (!strncmp(line, "type: ", 6)) sscanf(line + 6, "%31s", n->type);
    if (!strncmp(line, "dimension: ", 11)) n->dimension = atoi(line + 11);
    if (!strncmp(line, "sizes: ", 7))
      sscanf(line + 7, "%zu %zu %zu %zu", &n->sizes[0], &n->sizes[1], &n->sizes[2], &n->sizes[3]);
    if (!strncmp(line, "spacings: ", 10)) {
      /* A vector axis's spacing is "nan": read the last three values. */
      char a[4][64] = {{0}};
      int k = sscanf(line + 10, "%63s %63s %63s %63s", a[0], a[1], a[2], a[3]), i;
      for (i = 0; i < 3 && k >= 3; i++) n->spacings[i] = atof(a[k - 3 + i]);
    }
    if (!strncmp(line, "shrec_isovalue:=", 16)) {
      n->isovalue = atof(line + 16);
      n->has_isovalue = 1;
    }
    if (!strncmp(line, "encoding: ", 10) && strncmp(line + 10, "raw", 3)) {
      fclose(f);
      return 2;
    }
  }
  {
    long start = ftell(f);
    fseek(f, 0, SEEK_END);
    n->bytes = (size_t)(ftell(f) - start);
    fseek(f, start, SEEK_SET);
  }
  n->data = malloc(n->bytes ? n->bytes : 1);
  if (!n->data || fread(n->data, 1, n->bytes, f) != n->bytes) {
    fclose(f);
    return 3;
  }
  fclose(f);
  return 0;
}

/* The "triangles" count in a stats JSON file written by the command line. */
static long test_cli_triangles(const char *path, const char *key) {
  FILE *f = fopen(path, "rb");
  static char text[1 << 16];
  size_t n;
  const char *p;
  if (!f) return -1;
  n = fread(text, 1, sizeof text - 1, f);
  fclose(f);
  text[n] = 0;
  p = strstr(text, key);
  return p ? atol(p + strlen(key)) : -1;
}

#endif
