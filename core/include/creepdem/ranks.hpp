// Sweep members spread over MPI ranks. MPI is used only when the process was started by a launcher
// (mpirun, srun: detected from their environment); a plain `creepdem run` never touches MPI, and a build
// without MPI behaves as a single rank.
#pragma once

namespace creepdem::ranks {

int rank();     // 0 without MPI
int size();     // 1 without MPI
void barrier(); // waits for every rank (no-op without MPI)
void finalize();  // at exit (no-op without MPI)
// Combines a failure flag: true on every rank if any rank failed (so all stop together).
bool any(bool failed);

}  // namespace creepdem::ranks
