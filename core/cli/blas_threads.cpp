// OpenBLAS comes in through hypre (LAPACK and BLAS, Debian's libblas.so.3 alternative). Loaded, it starts a
// thread per further core that polls for work with sched_yield for about 0.13 s before it sleeps (2^28 TSC
// ticks), and again after each threaded BLAS call. On this project's 2-core machine that thread took a whole
// core from the force loop's two threads at the start of every run (perf: 0.13 s of samples in it, the two
// OpenMP threads sharing one core meanwhile; 1,500 Hooke-box steps on two threads 2% slower). creepdem calls BLAS
// only in hypre's small dense solves, which one thread does as fast. The environment variable, read by OpenBLAS
// at load, is too late to set from here, so the pool is stopped through OpenBLAS's own functions, looked up at
// run time so that a build with another BLAS, or none, links and runs the same.
#include "blas_threads.hpp"

#include <dlfcn.h>

#include <cstdlib>

namespace creepdem::cli {

void quiet_blas_threads() {
  // The user's choice for OpenBLAS (OMP_NUM_THREADS, which it also reads, is meant for creepdem's own threads).
  if (std::getenv("OPENBLAS_NUM_THREADS") || std::getenv("GOTO_NUM_THREADS")) return;
  using SetThreads = void (*)(int);
  using Shutdown = int (*)();
  auto set_threads = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  auto shutdown = reinterpret_cast<Shutdown>(dlsym(RTLD_DEFAULT, "blas_thread_shutdown_"));
  if (!set_threads || !shutdown) return;
  // One thread first, so that no later BLAS call hands work to a pool (and restarts it); then the pool joined.
  set_threads(1);
  shutdown();
}

}  // namespace creepdem::cli
