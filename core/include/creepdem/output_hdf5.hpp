// The results file of a run (HDF5): a time series table, particle/contact snapshots, provenance.
//
// Layout (docs/hdf5_layout.md has every dataset, shape, dtype and unit):
//   /run                 attributes: provenance key/value strings given by the caller
//   /units               attributes: quantity -> SI unit
//   /timeseries/<name>   1-D float64, extendible; `time` (s) first, then the columns the caller registers
//   /snapshots/NNNNNN    group per snapshot (6-digit index) with attributes time, step and the particle
//                        and contact datasets of a World
// The file is written under a temporary name in the destination folder and renamed into place by close();
// a ResultsFile destroyed without close() deletes its temporary, so the final path never holds a partial run.
#pragma once
#include <creepdem/atomic_file.hpp>

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace creepdem {

class World;

struct ResultsOptions {
  size_t block_rows = 1024;  // time series rows buffered in memory before a write (also the chunk length)
  int deflate = 0;           // 0: snapshots uncompressed (fastest); 1..9: shuffle + gzip of snapshot datasets
};

class ResultsFile {
 public:
  // Creates the file at a temporary name next to `path`. Throws creepdem::Error naming `path` when the
  // folder does not exist or is not writable.
  explicit ResultsFile(const std::string& path, ResultsOptions options = {});
  ~ResultsFile();  // without close(): the temporary is deleted, nothing appears at `path`
  ResultsFile(ResultsFile&&) noexcept;
  ResultsFile& operator=(ResultsFile&&) noexcept;
  ResultsFile(const ResultsFile&) = delete;
  ResultsFile& operator=(const ResultsFile&) = delete;

  const std::string& path() const;
  const std::string& tmp_path() const;  // where the data is until close()

  // Provenance: string attributes of /run (e.g. "version", "config", "git_commit", "started").
  void set_run_attribute(const std::string& key, const std::string& value);
  void set_run_attributes(const std::vector<std::pair<std::string, std::string>>& attributes);

  // Time series. `time` (s) is always column 0; add_series registers further columns, in order, before
  // the first row. Returns the column index (1, 2, ...).
  int add_series(const std::string& name, const std::string& unit);
  size_t series_count() const;  // columns including time
  // One row: time followed by one value per registered column (count must match).
  void append_row(std::initializer_list<double> values);
  void append_row(const std::vector<double>& values);
  void append_row(const double* values, size_t count);
  // `rows` rows stored row-major (rows x series_count()).
  void append_rows(const double* values, size_t rows);
  size_t rows() const;  // rows appended so far (written + buffered)

  // Writes /snapshots/<index> from the world: particles and the active contacts. Returns the index.
  int write_snapshot(const World& world);
  int snapshot_count() const;

  // Writes buffered rows and flushes HDF5 metadata, so the temporary file is readable if the run dies.
  void flush();
  // Flushes, closes the HDF5 file and renames it to path(). Further calls throw.
  void close();
  bool is_open() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Impl& open_impl(const char* what);
};

}  // namespace creepdem
