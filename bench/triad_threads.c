/* The memory bandwidth one core and two get: a triad a[i] = b[i] + 3 c[i] over three arrays of the size given
 * (MB each), split over the OpenMP threads (static schedule), repeated until some 2 GB have moved, best of 10.
 * The anchors' membw.c measures one core; this measures how the bandwidth grows with the second, which bounds the
 * thread scaling of every loop that streams more than the caches hold (bench/README.md, "Know the limit").
 * Usage: OMP_NUM_THREADS=T OMP_PROC_BIND=true triad_threads MB */
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char** argv) {
  const double mb = argc > 1 ? atof(argv[1]) : 0;
  if (!(mb > 0)) {
    fprintf(stderr, "usage: %s MB (the size of each of the three arrays, > 0)\n", argv[0]);
    return 2;
  }
  const size_t n = (size_t)(mb * 1024 * 1024 / 8);
  double *a = malloc(n * 8), *b = malloc(n * 8), *c = malloc(n * 8);
  if (!a || !b || !c) {
    fprintf(stderr, "%s: cannot allocate 3 x %.1f MB\n", argv[0], mb);
    return 1;
  }
  /* First touch by the threads that will stream each part. */
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) a[i] = 0, b[i] = 1, c[i] = 2;
  const int reps = (int)(2e9 / (24.0 * (double)n)) + 1;
  double best = 1e30;
  for (int r = 0; r < 10; ++r) {
    const double t0 = omp_get_wtime();
#pragma omp parallel
    for (int k = 0; k < reps; ++k) {
#pragma omp for schedule(static)
      for (size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    }
    const double t = omp_get_wtime() - t0;
    if (t < best) best = t;
  }
  printf("arrays 3 x %.1f MB, threads %d: triad %.1f GB/s (check %g)\n", mb, omp_get_max_threads(),
         24.0 * (double)n * reps / best / 1e9, a[n / 2]);
  return 0;
}
