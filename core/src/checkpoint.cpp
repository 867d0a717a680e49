// Checkpoint files (checkpoint.hpp): the state is serialised field by field into a byte buffer (plain
// values and vectors of plain values, in this build's native layout), stored as one HDF5 dataset.
#include <creepdem/atomic_file.hpp>
#include <creepdem/checkpoint.hpp>
#include <creepdem/errors.hpp>
#include <fmt/format.h>
#include <hdf5.h>

#include <cstring>
#include <type_traits>

namespace creepdem {

namespace fs = std::filesystem;
constexpr int kFormatVersion = 1;

struct CheckpointAccess {
  static std::vector<Vec3>& build_pos(World& w) { return w.build_pos_; }
  static std::vector<Vec3>& build_wall_pos(World& w) { return w.build_wall_pos_; }
  static double& skin(World& w) { return w.skin_; }
  static bool& pairs_valid(World& w) { return w.pairs_valid_; }
  // A restored pair list has no incidence lists yet (they are derived, not stored).
  static void pairs_replaced(World& w) { w.incidence_valid_ = false; }
};

namespace {

// Values copied as bytes: trivially copyable ones, and fixed-size Eigen values and the plain structs made of
// them (Eigen declares copy operations, so the trait says no, but their bytes are their whole state).
template <class T>
constexpr bool kPlain = std::is_trivially_copyable_v<T> || std::is_same_v<T, Vec3> || std::is_same_v<T, Quat> ||
                        std::is_same_v<T, PeriodicBox> || std::is_same_v<T, Settings> || std::is_same_v<T, Servo>;

// ---- the byte buffer --------------------------------------------------------------------------------------
struct Writer {
  std::vector<char> bytes;
  template <class T>
  void put(const T& v) {
    static_assert(kPlain<T>);
    const char* p = reinterpret_cast<const char*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put(const std::string& s) {
    put(uint64_t(s.size()));
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  template <class T>
  void put(const std::vector<T>& v) {
    put(uint64_t(v.size()));
    if constexpr (kPlain<T>) {
      const char* p = reinterpret_cast<const char*>(v.data());
      bytes.insert(bytes.end(), p, p + v.size() * sizeof(T));
    } else {
      for (const auto& x : v) put(x);
    }
  }
};

struct Reader {
  const std::vector<char>& bytes;
  size_t at = 0;
  std::string file;
  void need(size_t n) {
    if (at + n > bytes.size()) throw Error(fmt::format("{}: the checkpoint is truncated or corrupt", file));
  }
  template <class T>
  void get(T& v) {
    static_assert(kPlain<T>);
    need(sizeof(T));
    std::memcpy(static_cast<void*>(&v), bytes.data() + at, sizeof(T));
    at += sizeof(T);
  }
  void get(std::string& s) {
    uint64_t n = 0;
    get(n);
    need(n);
    s.assign(bytes.data() + at, n);
    at += n;
  }
  template <class T>
  void get(std::vector<T>& v) {
    uint64_t n = 0;
    get(n);
    if (n > bytes.size()) throw Error(fmt::format("{}: the checkpoint is truncated or corrupt", file));
    if constexpr (kPlain<T>) {
      need(n * sizeof(T));
      v.resize(n);
      std::memcpy(static_cast<void*>(v.data()), bytes.data() + at, n * sizeof(T));
      at += n * sizeof(T);
    } else {
      v.resize(n);
      for (auto& x : v) get(x);
    }
  }
};

// ---- the state, one function for both directions ------------------------------------------------------------
// `io` is a Writer (put) or a Reader (get); fields are visited in one order for both.
template <class IO, class V>
void field(IO& io, V& v) {
  if constexpr (std::is_same_v<IO, Writer>) io.put(v);
  else io.get(v);
}

template <class IO>
void visit(IO& io, World& w, StageHost& host, std::vector<std::string>& model_names) {
  auto& P = w.particles;
  for (auto* v : {&P.pos, &P.vel, &P.force, &P.omega, &P.torque}) field(io, *v);
  for (auto* v : {&P.radius, &P.mass, &P.inertia}) field(io, *v);
  field(io, P.phase), field(io, P.group), field(io, P.clump), field(io, P.fixed);

  uint64_t nclumps = w.clumps.size();
  field(io, nclumps);
  w.clumps.resize(nclumps);
  for (auto& c : w.clumps) {
    field(io, c.members), field(io, c.body_offsets), field(io, c.pos), field(io, c.vel), field(io, c.omega);
    field(io, c.orientation), field(io, c.mass), field(io, c.inertia_principal), field(io, c.force),
        field(io, c.torque);
  }
  uint64_t nwalls = w.walls.size();
  field(io, nwalls);
  w.walls.resize(nwalls);
  for (auto& wl : w.walls) {
    field(io, wl.name), field(io, wl.point), field(io, wl.normal), field(io, wl.velocity), field(io, wl.force);
    field(io, wl.stiffness), field(io, wl.servo), field(io, wl.enabled);
  }
  // Contact models: the plugin is found again by name when read (the pointer is of this process).
  uint64_t nmodels = w.models.size();
  field(io, nmodels);
  w.models.resize(nmodels);
  model_names.resize(nmodels);
  for (size_t m = 0; m < nmodels; ++m) {
    auto& cm = w.models[m];
    if constexpr (std::is_same_v<IO, Writer>) model_names[m] = cm.name;
    field(io, model_names[m]);
    cm.name = model_names[m];
    field(io, cm.history_size), field(io, cm.tangent_slots), field(io, cm.param_table), field(io, cm.param_count);
    field(io, cm.kn0), field(io, cm.ks0);
  }
  auto& C = w.pairs;
  field(io, C.i), field(io, C.j);
  for (auto& im : C.image) field(io, im);
  field(io, C.flags), field(io, C.model), field(io, C.param_set), field(io, C.history), field(io, C.fn);
  field(io, C.fs), field(io, C.normal), field(io, C.overlap), field(io, C.history_stride);
  if constexpr (!std::is_same_v<IO, Writer>) CheckpointAccess::pairs_replaced(w);
  field(io, w.box), field(io, w.settings), field(io, w.time), field(io, w.step_count), field(io, w.neighbor_builds);
  field(io, w.particle_assign), field(io, w.wall_assign);
  field(io, CheckpointAccess::build_pos(w)), field(io, CheckpointAccess::build_wall_pos(w));
  field(io, CheckpointAccess::skin(w)), field(io, CheckpointAccess::pairs_valid(w));

  // The host: blackboard, results, curves, series, log lines, snapshots taken.
  uint64_t n = host.arrays.size();
  field(io, n);
  if constexpr (std::is_same_v<IO, Writer>) {
    for (auto& [k, v] : host.arrays) io.put(k), io.put(v);
  } else {
    host.arrays.clear();
    for (uint64_t a = 0; a < n; ++a) {
      std::string k;
      std::vector<double> v;
      io.get(k), io.get(v);
      host.arrays[k] = std::move(v);
    }
  }
  n = host.texts.size();
  field(io, n);
  if constexpr (std::is_same_v<IO, Writer>) {
    for (auto& [k, v] : host.texts) io.put(k), io.put(v);
  } else {
    host.texts.clear();
    for (uint64_t a = 0; a < n; ++a) {
      std::string k, v;
      io.get(k), io.get(v);
      host.texts[k] = v;
    }
  }
  n = host.results.size();
  field(io, n);
  host.results.resize(n);
  for (auto& [k, v] : host.results) {
    field(io, k);
    uint8_t is_text = std::holds_alternative<std::string>(v);
    field(io, is_text);
    if (is_text) {
      std::string s = std::holds_alternative<std::string>(v) ? std::get<std::string>(v) : std::string();
      field(io, s);
      v = s;
    } else {
      double d = std::holds_alternative<double>(v) ? std::get<double>(v) : 0.0;
      field(io, d);
      v = d;
    }
  }
  n = host.curves.size();
  field(io, n);
  host.curves.resize(n);
  for (auto& r : host.curves) field(io, r.curve), field(io, r.time_s), field(io, r.stress_mpa), field(io, r.temperature_c),
                              field(io, r.strain);
  field(io, host.series.names), field(io, host.series.units);
  n = host.series.rows.size();
  field(io, n);
  host.series.rows.resize(n);
  for (auto& row : host.series.rows) field(io, row);
  field(io, host.log_lines);
  n = host.snapshots.size();
  field(io, n);
  host.snapshots.resize(n);
  for (auto& [t, label] : host.snapshots) field(io, t), field(io, label);
}

// ---- HDF5 -------------------------------------------------------------------------------------------------
void put_attribute(hid_t obj, const char* name, const std::string& text) {
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, text.empty() ? 1 : text.size());
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, type, text.empty() ? "" : text.c_str());
  H5Aclose(a), H5Sclose(space), H5Tclose(type);
}
std::string get_attribute(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return "";
  const hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  const hid_t type = H5Aget_type(a);
  std::string s(H5Tget_size(type), '\0');
  H5Aread(a, type, s.data());
  H5Tclose(type), H5Aclose(a);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  return s;
}

}  // namespace

void write_checkpoint(const fs::path& file, const StageHost& host_const, const CheckpointMeta& meta) {
  // visit() reads through non-const references (one function for both directions); writing only reads.
  StageHost& host = const_cast<StageHost&>(host_const);
  // No stage deforms a periodic box (only the Hooke-box benchmark does), so its state is not in the format.
  if (host.world.box_deformation().active())
    throw Error(fmt::format("{}: a World whose periodic box deforms cannot be checkpointed", file.string()));
  Writer w;
  std::vector<std::string> names;
  visit(w, host.world, host, names);
  Writer tail;
  tail.put(meta.log_text);
  tail.put(uint64_t(meta.stage_times.size()));
  for (const auto& [name, s] : meta.stage_times) tail.put(name), tail.put(s);
  const fs::path tmp = file.string() + ".tmp";
  H5E_BEGIN_TRY {
    const hid_t f = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (f < 0) throw Error(fmt::format("{}: cannot write the checkpoint", tmp.string()));
    auto bytes_dataset = [&](const char* name, const std::vector<char>& b) {
      const hsize_t dims[1] = {hsize_t(b.size())};
      const hid_t space = H5Screate_simple(1, dims, nullptr);
      const hid_t d = H5Dcreate2(f, name, H5T_NATIVE_UINT8, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      const herr_t ok = b.empty() ? 0 : H5Dwrite(d, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, b.data());
      H5Dclose(d), H5Sclose(space);
      return ok >= 0;
    };
    const bool ok = bytes_dataset("state", w.bytes) && bytes_dataset("run", tail.bytes);
    put_attribute(f, "format_version", std::to_string(kFormatVersion));
    put_attribute(f, "stages_done", std::to_string(meta.stages_done));
    put_attribute(f, "pipeline", meta.pipeline);
    if (H5Fclose(f) < 0 || !ok) throw Error(fmt::format("{}: writing the checkpoint failed", tmp.string()));
  }
  H5E_END_TRY;
  std::error_code ec;
  fs::rename(tmp, file, ec);
  if (ec) throw Error(fmt::format("{}: cannot rename the checkpoint into place: {}", file.string(), ec.message()));
}

std::string checkpoint_pipeline(const fs::path& file) {
  if (!fs::is_regular_file(file)) throw Error(fmt::format("{}: no such file", file.string()));
  std::string pipeline;
  H5E_BEGIN_TRY {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw Error(fmt::format("{}: cannot open the checkpoint (not an HDF5 file?)", file.string()));
    pipeline = get_attribute(f, "pipeline");
    H5Fclose(f);
  }
  H5E_END_TRY;
  if (pipeline.empty())
    throw Error(fmt::format("{}: an HDF5 file without a checkpoint's 'pipeline' record (not a creepdem checkpoint or "
                            "specimen)",
                            file.string()));
  return pipeline;
}

CheckpointMeta read_checkpoint(const fs::path& file, StageHost& host, const std::string& expected_pipeline) {
  CheckpointMeta meta;
  std::vector<char> state, run;
  H5E_BEGIN_TRY {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw Error(fmt::format("{}: cannot open the checkpoint (not an HDF5 file?)", file.string()));
    const std::string version = get_attribute(f, "format_version");
    meta.pipeline = get_attribute(f, "pipeline");
    const std::string done = get_attribute(f, "stages_done");
    auto bytes_dataset = [&](const char* name, std::vector<char>& b) {
      const hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
      if (d < 0) return false;
      const hid_t space = H5Dget_space(d);
      hsize_t dims[1] = {0};
      H5Sget_simple_extent_dims(space, dims, nullptr);
      b.resize(dims[0]);
      const herr_t ok = b.empty() ? 0 : H5Dread(d, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, b.data());
      H5Sclose(space), H5Dclose(d);
      return ok >= 0;
    };
    const bool ok = bytes_dataset("state", state) && bytes_dataset("run", run);
    H5Fclose(f);
    if (!ok) throw Error(fmt::format("{}: the checkpoint lacks its state or run dataset", file.string()));
    if (version != std::to_string(kFormatVersion))
      throw Error(fmt::format("{}: checkpoint format version '{}', this creepdem reads {}", file.string(), version,
                              kFormatVersion));
    meta.stages_done = std::stoul(done.empty() ? "0" : done);
  }
  H5E_END_TRY;
  if (meta.pipeline != expected_pipeline)
    throw Error(fmt::format("{}: the checkpoint belongs to another pipeline or other parameters than this run; "
                            "run without --resume to start afresh (or restore the pipeline it was made for)",
                            file.string()));
  Reader r{state, 0, file.string()};
  std::vector<std::string> names;
  visit(r, host.world, host, names);
  for (size_t m = 0; m < names.size(); ++m) {
    try {
      host.world.models[m].info = &host.registry().get(names[m], CREEPDEM_KIND_CONTACT).info();
    } catch (const Error& e) {
      throw Error(fmt::format("{}: contact model '{}' of the checkpoint: {}", file.string(), names[m], e.what()));
    }
  }
  Reader t{run, 0, file.string()};
  t.get(meta.log_text);
  uint64_t n = 0;
  t.get(n);
  if (n > run.size()) throw Error(fmt::format("{}: the checkpoint is truncated or corrupt", file.string()));
  meta.stage_times.resize(n);
  for (auto& [name, s] : meta.stage_times) t.get(name), t.get(s);
  host.faults.reset();
  host.quasi_static.reset();
  return meta;
}

}  // namespace creepdem
