#include "member_processes.hpp"

#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

extern char** environ;

namespace creepdem {

namespace {
using Clock = std::chrono::steady_clock;

struct Running {
  size_t member;
  pid_t pid;
  Clock::time_point start;
};

pid_t spawn(const std::vector<std::string>& argv, std::string& error) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], nullptr, nullptr, args.data(), environ);
  if (rc != 0) {
    error = fmt::format("cannot start {}: {}", argv[0], std::strerror(rc));
    return -1;
  }
  return pid;
}

std::string exit_text(int status) {
  if (WIFEXITED(status)) return fmt::format("exit status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {} ({})", WTERMSIG(status), strsignal(WTERMSIG(status)));
  return "stopped";
}
}  // namespace

std::string run_member_processes(const std::vector<MemberProcess>& members, int jobs, bool quiet,
                                 volatile int* interrupt) {
  std::vector<bool> started(members.size(), false);
  std::vector<Running> running;
  std::string failure;
  bool forwarded = false;
  size_t done = 0;
  // A member waits while a running one shares a specimen-cache entry with it that is not written yet.
  const auto waits_for_specimen = [&](size_t k) {
    for (const Running& r : running)
      for (const auto& mine : members[k].shared_specimens)
        for (const auto& theirs : members[r.member].shared_specimens)
          if (mine == theirs && !std::filesystem::exists(mine)) return true;
    return false;
  };
  while (true) {
    const bool stopping = !failure.empty() || (interrupt && *interrupt);
    if (interrupt && *interrupt && !forwarded) {
      for (const Running& r : running) kill(r.pid, SIGTERM);
      forwarded = true;
    }
    // Start what may start.
    for (size_t k = 0; !stopping && k < members.size() && int(running.size()) < jobs; ++k) {
      if (started[k] || waits_for_specimen(k)) continue;
      std::string error;
      const pid_t pid = spawn(members[k].argv, error);
      started[k] = true;
      if (pid < 0) {
        failure = fmt::format("sweep member {}: {}", members[k].label(), error);
        break;
      }
      running.push_back({k, pid, Clock::now()});
      if (!quiet) fmt::print(stderr, "== sweep member {}: {} started (process {})\n", members[k].number, members[k].label(), pid);
    }
    if (running.empty()) break;
    // Reap whoever has finished; otherwise look again shortly (a specimen may have appeared meanwhile).
    bool reaped = false;
    for (size_t r = 0; r < running.size();) {
      int status = 0;
      const pid_t got = waitpid(running[r].pid, &status, WNOHANG);
      if (got == 0 || (got < 0 && errno == EINTR)) {
        ++r;
        continue;
      }
      const size_t k = running[r].member;
      const double seconds = std::chrono::duration<double>(Clock::now() - running[r].start).count();
      ++done;
      if (got < 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        if (failure.empty())
          failure = fmt::format("sweep member {} failed ({}); its error is above, its log is {}", members[k].label(),
                                got < 0 ? std::strerror(errno) : exit_text(status), (members[k].folder / "log.txt").string());
      } else if (!quiet) {
        fmt::print(stderr, "== sweep member {}: {} done in {:.1f} s ({} of the {} to run finished)\n", members[k].number,
                   members[k].label(), seconds, done, members.size());
      }
      running.erase(running.begin() + long(r));
      reaped = true;
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (interrupt && *interrupt) return "interrupted";  // the members' own failures are then just that
  return failure;
}

}  // namespace creepdem
