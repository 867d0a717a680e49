// OpenBLAS's thread pool, which the solver libraries bring in and creepdem does not use.
#pragma once

namespace creepdem::cli {

// When the user has not chosen OPENBLAS_NUM_THREADS: OpenBLAS set to one thread and its idle pool stopped.
// Does nothing when the process has no OpenBLAS.
void quiet_blas_threads();

}  // namespace creepdem::cli
