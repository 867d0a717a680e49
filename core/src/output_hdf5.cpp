// ResultsFile: the HDF5 results of a run (layout in output_hdf5.hpp and docs/hdf5_layout.md).
#include <creepdem/errors.hpp>
#include <creepdem/output_hdf5.hpp>
#include <creepdem/world.hpp>

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <fmt/format.h>

namespace creepdem {
namespace {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are written as N x 3 doubles");

// Owns one HDF5 identifier; closes it with the matching H5?close.
class H5Id {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Id() = default;
  H5Id(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  H5Id(H5Id&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  H5Id& operator=(H5Id&& o) noexcept {
    if (this != &o) reset(), id_ = std::exchange(o.id_, H5I_INVALID_HID), closer_ = o.closer_;
    return *this;
  }
  ~H5Id() { reset(); }
  herr_t reset() {
    herr_t rc = 0;
    if (id_ >= 0 && closer_) rc = closer_(id_);
    id_ = H5I_INVALID_HID;
    return rc;
  }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// The innermost message on HDF5's error stack (e.g. "unable to open file"), then the stack is cleared.
std::string hdf5_error_text() {
  std::string text;
  auto walk = [](unsigned n, const H5E_error2_t* e, void* data) -> herr_t {
    auto& out = *static_cast<std::string*>(data);
    if (e->desc && *e->desc) out = fmt::format("{}{}{}", out, out.empty() ? "" : "; ", e->desc);
    return n >= 2 ? -1 : 0;  // the first entries are the most specific ones
  };
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, walk, &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? "unknown HDF5 error" : text;
}

// Throws a creepdem::Error naming the results file when an HDF5 call failed (negative return).
template <class T>
T check(T rc, const std::string& path, const std::string& what) {
  if (rc < 0) throw Error(fmt::format("HDF5 error in '{}': {}: {}", path, what, hdf5_error_text()));
  return rc;
}

H5Id check_id(hid_t id, H5Id::Closer closer, const std::string& path, const std::string& what) {
  return H5Id(check(id, path, what), closer);
}

H5Id string_type(const std::string& path) {
  H5Id t = check_id(H5Tcopy(H5T_C_S1), H5Tclose, path, "string type");
  check(H5Tset_size(t, H5T_VARIABLE), path, "string type");
  check(H5Tset_cset(t, H5T_CSET_UTF8), path, "string type");
  return t;
}

void delete_attribute_if_present(hid_t obj, const std::string& name, const std::string& path) {
  if (check(H5Aexists(obj, name.c_str()), path, "attribute " + name) > 0)
    check(H5Adelete(obj, name.c_str()), path, "attribute " + name);
}

// Variable-length UTF-8 scalar: h5py returns it as a Python str.
void write_string_attribute(hid_t obj, const std::string& name, const std::string& value, const std::string& path) {
  delete_attribute_if_present(obj, name, path);
  H5Id type = string_type(path);
  H5Id space = check_id(H5Screate(H5S_SCALAR), H5Sclose, path, "attribute " + name);
  H5Id attr = check_id(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, path,
                       "attribute " + name);
  const char* text = value.c_str();
  check(H5Awrite(attr, type, &text), path, "attribute " + name);
}

void write_string_list_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values,
                                 const std::string& path) {
  delete_attribute_if_present(obj, name, path);
  H5Id type = string_type(path);
  const hsize_t n = values.size();
  H5Id space = check_id(H5Screate_simple(1, &n, nullptr), H5Sclose, path, "attribute " + name);
  H5Id attr = check_id(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, path,
                       "attribute " + name);
  std::vector<const char*> texts;
  for (const auto& v : values) texts.push_back(v.c_str());
  const char* none = "";  // HDF5 rejects a null buffer even for zero elements
  check(H5Awrite(attr, type, texts.empty() ? &none : texts.data()), path, "attribute " + name);
}

// Numeric attribute: scalar when count == 1, else a 1-D array.
void write_numeric_attribute(hid_t obj, const std::string& name, hid_t file_type, hid_t mem_type, const void* data,
                             hsize_t count, const std::string& path) {
  delete_attribute_if_present(obj, name, path);
  H5Id space = count == 1 ? check_id(H5Screate(H5S_SCALAR), H5Sclose, path, "attribute " + name)
                          : check_id(H5Screate_simple(1, &count, nullptr), H5Sclose, path, "attribute " + name);
  H5Id attr = check_id(H5Acreate2(obj, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, path,
                       "attribute " + name);
  check(H5Awrite(attr, mem_type, data), path, "attribute " + name);
}

// Group whose links and attributes keep their creation order (h5py then lists them in that order).
H5Id create_ordered_group(hid_t parent, const std::string& name, const std::string& path) {
  H5Id gcpl = check_id(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, path, "group " + name);
  check(H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), path, "group " + name);
  check(H5Pset_attr_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), path, "group " + name);
  return check_id(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose, path, "group " + name);
}

// A fixed-shape (rows x cols, or rows when cols == 0) dataset written in one go, with a `unit` attribute.
struct ArraySpec {
  const char* name;
  hid_t file_type, mem_type;
  size_t element_size;
  hsize_t rows, cols;  // cols == 0: 1-D
  const void* data;
  const char* unit;
};

void write_array(hid_t group, const ArraySpec& a, int deflate, const std::string& path) {
  const std::string what = fmt::format("dataset {}", a.name);
  const int rank = a.cols == 0 ? 1 : 2;
  const hsize_t dims[2] = {a.rows, a.cols};
  H5Id space = check_id(H5Screate_simple(rank, dims, nullptr), H5Sclose, path, what);
  H5Id dcpl = check_id(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, path, what);
  if (deflate > 0 && a.rows > 0) {
    // Chunks of about 1 MiB: they fit HDF5's default chunk cache, so one write compresses each chunk once.
    const hsize_t row_bytes = a.element_size * std::max<hsize_t>(a.cols, 1);
    const hsize_t chunk[2] = {std::clamp<hsize_t>((1u << 20) / row_bytes, 1, a.rows), a.cols};
    check(H5Pset_chunk(dcpl, rank, chunk), path, what);
    check(H5Pset_shuffle(dcpl), path, what);
    check(H5Pset_deflate(dcpl, unsigned(deflate)), path, what);
  }
  H5Id dset = check_id(H5Dcreate2(group, a.name, a.file_type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose,
                       path, what);
  if (a.rows > 0) check(H5Dwrite(dset, a.mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, a.data), path, what);
  write_string_attribute(dset, "unit", a.unit, path);
}

ArraySpec doubles(const char* name, const std::vector<double>& v, const char* unit) {
  return {name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, sizeof(double), v.size(), 0, v.data(), unit};
}
ArraySpec vectors(const char* name, const std::vector<Vec3>& v, const char* unit) {
  return {name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, sizeof(double), v.size(), 3, v.data(), unit};
}
ArraySpec int32s(const char* name, const std::vector<int32_t>& v, hsize_t cols, const char* unit) {
  return {name, H5T_STD_I32LE, H5T_NATIVE_INT32, sizeof(int32_t), v.size() / std::max<hsize_t>(cols, 1), cols,
          v.data(), unit};
}
ArraySpec uint8s(const char* name, const std::vector<uint8_t>& v, const char* unit) {
  return {name, H5T_STD_U8LE, H5T_NATIVE_UINT8, 1, v.size(), 0, v.data(), unit};
}
ArraySpec int8s(const char* name, const std::vector<int8_t>& v, hsize_t cols, const char* unit) {
  return {name, H5T_STD_I8LE, H5T_NATIVE_INT8, 1, v.size() / cols, cols, v.data(), unit};
}

// Units of the snapshot quantities, written to /units for readers that want one table.
constexpr std::array<std::pair<const char*, const char*>, 18> kSnapshotUnits{{
    {"time", "s"},
    {"step", "1"},
    {"position", "m"},
    {"velocity", "m/s"},
    {"radius", "m"},
    {"mass", "kg"},
    {"phase", "1 (0 aggregate, 1 mortar)"},
    {"group", "1 (-1 none)"},
    {"clump", "1 (-1 free sphere)"},
    {"pair", "1 (particle indices; j = -1 - wall index for wall contacts)"},
    {"image", "1 (periodic box lengths added to j)"},
    {"normal_force", "N (> 0 compression)"},
    {"shear_force", "N (on particle i)"},
    {"normal", "1 (unit vector from i to j)"},
    {"overlap", "m (> 0 compression)"},
    {"bonded", "1 (0/1)"},
    {"wall_force", "N (force of the particles on the wall)"},
    {"wall_point", "m"},
}};

}  // namespace

struct ResultsFile::Impl {
  AtomicPath target;  // declared first: destroyed last, after every HDF5 handle is closed
  ResultsOptions options;
  H5Id file, run, units, series_group, snapshots;
  std::vector<std::string> names;
  std::vector<H5Id> datasets;                // one per column, time first
  std::vector<std::vector<double>> buffer;  // rows not yet written, per column
  hsize_t written = 0;
  int snapshot_next = 0;

  Impl(const std::string& path, ResultsOptions opts) : target(path), options(opts) {
    if (options.block_rows == 0) options.block_rows = 1;
    // Errors become exceptions with HDF5's message; the library's own printing to stderr would duplicate it.
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    file = check_id(H5Fcreate(target.tmp().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose, path,
                    "create " + target.tmp());
    run = create_ordered_group(file, "run", path);
    units = create_ordered_group(file, "units", path);
    series_group = create_ordered_group(file, "timeseries", path);
    snapshots = create_ordered_group(file, "snapshots", path);
    write_string_attribute(units, "system", "SI", path);
    for (const auto& [q, u] : kSnapshotUnits) write_string_attribute(units, q, u, path);
    write_string_attribute(file, "format", "creepdem-results", path);
    const int version = 1;
    write_numeric_attribute(file, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT, &version, 1, path);
    add_column("time", "s");
  }

  const std::string& path() const { return target.path(); }

  void add_column(const std::string& name, const std::string& unit) {
    const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = options.block_rows;
    H5Id space = check_id(H5Screate_simple(1, &zero, &unlimited), H5Sclose, path(), "series " + name);
    H5Id dcpl = check_id(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, path(), "series " + name);
    check(H5Pset_chunk(dcpl, 1, &chunk), path(), "series " + name);
    datasets.push_back(check_id(
        H5Dcreate2(series_group, name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose,
        path(), "series " + name));
    write_string_attribute(datasets.back(), "unit", unit, path());
    names.push_back(name);
    buffer.emplace_back().reserve(options.block_rows);
    write_string_list_attribute(series_group, "columns", names, path());
  }

  // Extends every column by the buffered rows and writes them as one hyperslab each.
  void write_block() {
    const hsize_t n = buffer[0].size();
    if (n == 0) return;
    const hsize_t total = written + n;
    for (size_t c = 0; c < datasets.size(); ++c) {
      const std::string what = "append to series " + names[c];
      check(H5Dset_extent(datasets[c], &total), path(), what);
      H5Id fspace = check_id(H5Dget_space(datasets[c]), H5Sclose, path(), what);
      check(H5Sselect_hyperslab(fspace, H5S_SELECT_SET, &written, nullptr, &n, nullptr), path(), what);
      H5Id mspace = check_id(H5Screate_simple(1, &n, nullptr), H5Sclose, path(), what);
      check(H5Dwrite(datasets[c], H5T_NATIVE_DOUBLE, mspace, fspace, H5P_DEFAULT, buffer[c].data()), path(), what);
      buffer[c].clear();
    }
    written = total;
  }

  void append(const double* values) {
    for (size_t c = 0; c < buffer.size(); ++c) buffer[c].push_back(values[c]);
    if (buffer[0].size() >= options.block_rows) {
      write_block();
      check(H5Fflush(file, H5F_SCOPE_LOCAL), path(), "flush");  // a crashed run leaves a readable temporary
    }
  }

  void close_handles() {
    datasets.clear();
    snapshots.reset(), series_group.reset(), units.reset(), run.reset();
    check(file.reset(), path(), "close");
  }
};

ResultsFile::ResultsFile(const std::string& path, ResultsOptions options)
    : impl_(std::make_unique<Impl>(path, options)) {}

ResultsFile::~ResultsFile() = default;
ResultsFile::ResultsFile(ResultsFile&&) noexcept = default;
ResultsFile& ResultsFile::operator=(ResultsFile&&) noexcept = default;

ResultsFile::Impl& ResultsFile::open_impl(const char* what) {
  if (!impl_) throw Error(fmt::format("ResultsFile::{}: the file was moved from", what));
  if (impl_->file.get() < 0) throw Error(fmt::format("ResultsFile::{}: '{}' is already closed", what, impl_->path()));
  return *impl_;
}

const std::string& ResultsFile::path() const {
  static const std::string none;
  return impl_ ? impl_->target.path() : none;
}
const std::string& ResultsFile::tmp_path() const {
  static const std::string none;
  return impl_ ? impl_->target.tmp() : none;
}
bool ResultsFile::is_open() const { return impl_ && impl_->file.get() >= 0; }

void ResultsFile::set_run_attribute(const std::string& key, const std::string& value) {
  Impl& m = open_impl("set_run_attribute");
  if (key.empty()) throw Error(fmt::format("'{}': a run attribute needs a non-empty key", m.path()));
  write_string_attribute(m.run, key, value, m.path());
}

void ResultsFile::set_run_attributes(const std::vector<std::pair<std::string, std::string>>& attributes) {
  for (const auto& [k, v] : attributes) set_run_attribute(k, v);
}

int ResultsFile::add_series(const std::string& name, const std::string& unit) {
  Impl& m = open_impl("add_series");
  if (name.empty() || name.find('/') != std::string::npos || name == ".")
    throw Error(fmt::format("'{}': invalid time series name '{}'", m.path(), name));
  if (std::find(m.names.begin(), m.names.end(), name) != m.names.end())
    throw Error(fmt::format("'{}': time series '{}' registered twice", m.path(), name));
  if (rows() > 0)
    throw Error(fmt::format("'{}': time series '{}' added after the first row; register every column first",
                            m.path(), name));
  m.add_column(name, unit);
  write_string_attribute(m.units, name, unit, m.path());
  return int(m.names.size() - 1);
}

size_t ResultsFile::series_count() const { return impl_ ? impl_->names.size() : 0; }

size_t ResultsFile::rows() const { return impl_ ? size_t(impl_->written) + impl_->buffer[0].size() : 0; }

void ResultsFile::append_row(std::initializer_list<double> values) { append_row(values.begin(), values.size()); }
void ResultsFile::append_row(const std::vector<double>& values) { append_row(values.data(), values.size()); }

void ResultsFile::append_row(const double* values, size_t count) {
  Impl& m = open_impl("append_row");
  if (count != m.names.size())
    throw Error(fmt::format("'{}': a time series row needs {} values (time and {} columns), got {}", m.path(),
                            m.names.size(), m.names.size() - 1, count));
  m.append(values);
}

void ResultsFile::append_rows(const double* values, size_t nrows) {
  Impl& m = open_impl("append_rows");
  for (size_t r = 0; r < nrows; ++r) m.append(values + r * m.names.size());
}

int ResultsFile::write_snapshot(const World& world) {
  Impl& m = open_impl("write_snapshot");
  const std::string& path = m.path();
  const int index = m.snapshot_next;
  const std::string name = fmt::format("{:06d}", index);
  H5Id g = create_ordered_group(m.snapshots, name, path);
  const Particles& P = world.particles;
  const PairList& pl = world.pairs;

  // Active contacts only: the rest of the pair list is the broad phase's candidates.
  std::vector<size_t> active;
  for (size_t k = 0; k < pl.size(); ++k)
    if (pl.flags[k] & kActive) active.push_back(k);
  const size_t M = active.size();
  std::vector<int32_t> pair(2 * M);
  std::vector<double> fn(M), overlap(M);
  std::vector<Vec3> fs(M), normal(M);
  std::vector<uint8_t> bonded(M);
  std::vector<int8_t> image(world.box.enabled ? 3 * M : 0);
  for (size_t c = 0; c < M; ++c) {
    const size_t k = active[c];
    pair[2 * c] = pl.i[k], pair[2 * c + 1] = pl.j[k];
    fn[c] = pl.fn[k], fs[c] = pl.fs[k], normal[c] = pl.normal[k], overlap[c] = pl.overlap[k];
    bonded[c] = (pl.flags[k] & kBonded) ? 1 : 0;
    if (world.box.enabled)
      for (int d = 0; d < 3; ++d) image[3 * c + d] = pl.image[d][k];
  }

  const double time = world.time;
  const int64_t step = int64_t(world.step_count), np = int64_t(P.size()), nc = int64_t(M),
                nw = int64_t(world.walls.size());
  write_numeric_attribute(g, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &time, 1, path);
  write_numeric_attribute(g, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &step, 1, path);
  write_numeric_attribute(g, "particle_count", H5T_STD_I64LE, H5T_NATIVE_INT64, &np, 1, path);
  write_numeric_attribute(g, "contact_count", H5T_STD_I64LE, H5T_NATIVE_INT64, &nc, 1, path);
  write_numeric_attribute(g, "wall_count", H5T_STD_I64LE, H5T_NATIVE_INT64, &nw, 1, path);
  if (world.box.enabled) {
    write_numeric_attribute(g, "box_lo", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, world.box.lo.data(), 3, path);
    write_numeric_attribute(g, "box_hi", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, world.box.hi.data(), 3, path);
  }

  const int z = m.options.deflate;
  H5Id particles = create_ordered_group(g, "particles", path);
  write_array(particles, vectors("position", P.pos, "m"), z, path);
  write_array(particles, vectors("velocity", P.vel, "m/s"), z, path);
  write_array(particles, doubles("radius", P.radius, "m"), z, path);
  write_array(particles, doubles("mass", P.mass, "kg"), z, path);
  write_array(particles, uint8s("phase", P.phase, "1"), z, path);
  write_array(particles, int32s("group", P.group, 0, "1"), z, path);
  write_array(particles, int32s("clump", P.clump, 0, "1"), z, path);

  H5Id contacts = create_ordered_group(g, "contacts", path);
  {
    ArraySpec p = int32s("pair", pair, 2, "1");
    p.rows = M;  // also right when M == 0
    write_array(contacts, p, z, path);
  }
  write_array(contacts, doubles("normal_force", fn, "N"), z, path);
  write_array(contacts, vectors("shear_force", fs, "N"), z, path);
  write_array(contacts, vectors("normal", normal, "1"), z, path);
  write_array(contacts, doubles("overlap", overlap, "m"), z, path);
  write_array(contacts, uint8s("bonded", bonded, "1"), z, path);
  if (world.box.enabled) {
    ArraySpec im = int8s("image", image, 3, "1");
    im.rows = M;
    write_array(contacts, im, z, path);
  }

  // Walls: wall contacts refer to them by index (j = -1 - index).
  H5Id walls = create_ordered_group(g, "walls", path);
  std::vector<std::string> wall_names;
  std::vector<Vec3> point, wnormal, velocity, force;
  for (const Wall& w : world.walls)
    wall_names.push_back(w.name), point.push_back(w.point), wnormal.push_back(w.normal),
        velocity.push_back(w.velocity), force.push_back(w.force);
  write_string_list_attribute(walls, "names", wall_names, path);
  write_array(walls, vectors("point", point, "m"), 0, path);
  write_array(walls, vectors("normal", wnormal, "1"), 0, path);
  write_array(walls, vectors("velocity", velocity, "m/s"), 0, path);
  write_array(walls, vectors("force", force, "N"), 0, path);

  ++m.snapshot_next;
  return index;
}

int ResultsFile::snapshot_count() const { return impl_ ? impl_->snapshot_next : 0; }

void ResultsFile::flush() {
  Impl& m = open_impl("flush");
  m.write_block();
  check(H5Fflush(m.file, H5F_SCOPE_LOCAL), m.path(), "flush");
}

void ResultsFile::close() {
  Impl& m = open_impl("close");
  m.write_block();
  m.close_handles();
  m.target.commit();
}

}  // namespace creepdem
