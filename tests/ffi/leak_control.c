/* The control of the memory checks: extracts a small volume and drops the
 * result without shrec_result_free(). memcheck.sh must report the leak
 * (ctest expects this test to fail), or the memory checks prove nothing. */
#include "shrec.h"

#include <stdio.h>

int main(void) {
  static float v[8 * 8 * 8];
  const size_t dims[3] = {8, 8, 8};
  const double spacing[3] = {1, 1, 1}, origin[3] = {0, 0, 0};
  shrec_result *r = NULL;
  int i, j, k, st;
  for (k = 0; k < 8; k++)
    for (j = 0; j < 8; j++)
      for (i = 0; i < 8; i++) v[(k * 8 + j) * 8 + i] = (i > 2 && i < 6 && j > 2 && j < 6 && k > 2 && k < 6);
  st = shrec_extract(v, 512, SHREC_SCALAR_F32, dims, spacing, origin, NULL, 0,
                     "{\"method\": \"mc\", \"isovalue\": 0.5}", NULL, NULL, &r);
  printf("status %d, %zu triangles, result not freed\n", st, shrec_result_triangle_count(r));
  return st;
}
