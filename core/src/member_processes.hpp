// Sweep members run as worker processes, several at a time (`creepdem run --jobs N`): the runner builds each
// member's command line, this runs them. A worker is the creepdem executable itself running one member
// (`run FILE --sweep-member K ...`), so a member's results are those of a serial run with the worker's thread
// count. Processes rather than threads: HDF5 (Debian's build is not thread-safe), the BLAS and OpenMP each
// keep global state, and a crash in one member then cannot take the others down.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace creepdem {

struct MemberProcess {
  std::filesystem::path folder;   // its output folder, whose name is its label in messages
  std::string number;             // its place in the sweep, "3/27"
  std::string label() const { return folder.filename().string(); }
  std::vector<std::string> argv;  // the worker's whole command line (argv[0]: the executable)
  // Specimen-cache entries (one per preparation stage) that other members may share: while a running member
  // is building one of these (it does not exist yet), a member listing the same entry waits, so that the
  // specimen is built once and taken from the cache by the others.
  std::vector<std::filesystem::path> shared_specimens;
};

// Runs `members` at most `jobs` at a time, in list order except that a member waiting for a specimen lets
// later ones go first. Prints a line as each starts and ends unless quiet. On the first failure no more
// members are started and the running ones finish; when *interrupt becomes set, the running ones are sent
// SIGTERM (they stop at their next safe point) and none is started. Returns "" or what went wrong.
std::string run_member_processes(const std::vector<MemberProcess>& members, int jobs, bool quiet,
                                 volatile int* interrupt);

}  // namespace creepdem
