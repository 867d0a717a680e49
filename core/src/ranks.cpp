#include <creepdem/ranks.hpp>

#include <cstdlib>
#include <initializer_list>

#ifdef CREEPDEM_WITH_MPI
// The C API only: keep the deprecated C++ bindings (and their library) out.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace creepdem::ranks {

namespace {
#ifdef CREEPDEM_WITH_MPI
bool launched() {
  // Open MPI, MPICH/Hydra and Slurm each leave one of these in the environment of the ranks they start.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "SLURM_STEP_NUM_TASKS"})
    if (std::getenv(v)) return true;
  return false;
}
bool active() {
  static const bool on = [] {
    if (!launched()) return false;
    int done = 0;
    MPI_Initialized(&done);
    if (!done) MPI_Init(nullptr, nullptr);
    return true;
  }();
  return on;
}
#endif
}  // namespace

int rank() {
#ifdef CREEPDEM_WITH_MPI
  if (active()) {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
  }
#endif
  return 0;
}

int size() {
#ifdef CREEPDEM_WITH_MPI
  if (active()) {
    int s = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
  }
#endif
  return 1;
}

void barrier() {
#ifdef CREEPDEM_WITH_MPI
  if (active()) MPI_Barrier(MPI_COMM_WORLD);
#endif
}

bool any(bool failed) {
#ifdef CREEPDEM_WITH_MPI
  if (active()) {
    int mine = failed ? 1 : 0, all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    return all != 0;
  }
#endif
  return failed;
}

void finalize() {
#ifdef CREEPDEM_WITH_MPI
  int init = 0, fin = 0;
  MPI_Initialized(&init);
  MPI_Finalized(&fin);
  if (init && !fin) MPI_Finalize();
#endif
}

}  // namespace creepdem::ranks
