// Temporary-then-rename file writes (see atomic_file.hpp).
#include <creepdem/atomic_file.hpp>
#include <creepdem/errors.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fmt/format.h>
#include <utility>

namespace creepdem {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

// Hidden name in the same folder (rename is atomic only within one file system): .<name>.tmp-<pid>-<n>.
std::string temporary_name(const std::string& final_path, uint64_t n) {
  const std::filesystem::path p(final_path);
  const std::string name = "." + p.filename().string() + fmt::format(".tmp-{}-{}", ::getpid(), n);
  return (p.parent_path() / name).string();
}

// fsync so the rename never publishes a name whose data is still only in the page cache.
void sync_file(const std::string& file, const std::string& final_path) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw Error(fmt::format("cannot sync '{}' (temporary '{}'): {}", final_path, file, errno_text(errno)));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw Error(fmt::format("cannot sync '{}' (temporary '{}'): {}", final_path, file, errno_text(err)));
}

}  // namespace

AtomicPath::AtomicPath(std::string final_path) : path_(std::move(final_path)) {
  if (path_.empty()) throw Error("cannot write a file with an empty path");
  static std::atomic<uint64_t> counter{0};
  for (;;) {
    tmp_ = temporary_name(path_, counter++);
    // O_EXCL: never reuse (and later delete) a file someone else created; 0666 lets the umask decide.
    const int fd = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      return;
    }
    if (errno != EEXIST) {
      const int err = errno;
      tmp_.clear();
      throw Error(fmt::format("cannot create '{}': {}", path_, errno_text(err)));
    }
  }
}

AtomicPath::~AtomicPath() { discard(); }

AtomicPath::AtomicPath(AtomicPath&& other) noexcept
    : path_(std::move(other.path_)), tmp_(std::exchange(other.tmp_, {})), committed_(other.committed_) {}

AtomicPath& AtomicPath::operator=(AtomicPath&& other) noexcept {
  if (this != &other) {
    discard();
    path_ = std::move(other.path_);
    tmp_ = std::exchange(other.tmp_, {});
    committed_ = other.committed_;
  }
  return *this;
}

void AtomicPath::commit() {
  if (committed_) return;
  if (tmp_.empty()) throw Error(fmt::format("cannot commit '{}': its temporary file was discarded", path_));
  sync_file(tmp_, path_);
  if (std::rename(tmp_.c_str(), path_.c_str()) != 0)
    throw Error(fmt::format("cannot rename '{}' to '{}': {}", tmp_, path_, errno_text(errno)));
  committed_ = true;
  tmp_.clear();
}

void AtomicPath::discard() {
  if (!committed_ && !tmp_.empty()) {
    ::unlink(tmp_.c_str());  // best effort: a destructor must not throw
    tmp_.clear();
  }
}

void write_text_atomic(const std::string& path, std::string_view text) {
  AtomicPath target(path);
  std::FILE* f = std::fopen(target.tmp().c_str(), "wb");
  if (!f) throw Error(fmt::format("cannot write '{}': {}", path, errno_text(errno)));
  const size_t written = std::fwrite(text.data(), 1, text.size(), f);
  const int write_err = errno;
  if (std::fclose(f) != 0 || written != text.size())
    throw Error(fmt::format("cannot write '{}': {}", path, errno_text(written != text.size() ? write_err : errno)));
  target.commit();
}

}  // namespace creepdem
