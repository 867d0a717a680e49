// Atomic file replacement: write to a temporary name in the destination folder, rename over the final
// name only once the content is complete. A reader (or a crashed run) never sees a half-written file at
// the final path, and an existing file there survives until the new one is whole.
#pragma once
#include <string>
#include <string_view>

namespace creepdem {

// A temporary file reserved next to `final_path`. The constructor creates it (empty, exclusively) so a
// missing or read-only folder is reported at once, as a creepdem::Error naming `final_path`.
// commit() fsyncs the temporary and renames it to the final path; the destructor deletes the temporary
// when commit() was not called (e.g. an exception unwound the writer).
class AtomicPath {
 public:
  explicit AtomicPath(std::string final_path);
  ~AtomicPath();
  AtomicPath(AtomicPath&& other) noexcept;
  AtomicPath& operator=(AtomicPath&& other) noexcept;
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;

  const std::string& tmp() const { return tmp_; }
  const std::string& path() const { return path_; }
  bool committed() const { return committed_; }

  void commit();   // throws creepdem::Error (path and strerror) if the sync or the rename fails
  void discard();  // deletes the temporary now (no-op when committed or already discarded)

 private:
  std::string path_, tmp_;
  bool committed_ = false;
};

// Writes `text` to `path` atomically (temporary + fsync + rename).
void write_text_atomic(const std::string& path, std::string_view text);

}  // namespace creepdem
