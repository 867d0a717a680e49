// Results output: atomic writes, the HDF5 results file (read back with the HDF5 C API) and VTK files.
#define BOOST_TEST_MODULE output
#include <boost/test/unit_test.hpp>
#include <creepdem/atomic_file.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/output_hdf5.hpp>
#include <creepdem/output_vtk.hpp>
#include <creepdem/world.hpp>

#include <hdf5.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <functional>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;
using creepdem::Vec3;
using creepdem::World;

namespace {

// A fresh empty folder per test under the build tree, removed afterwards.
struct TempDir {
  fs::path dir;
  explicit TempDir(const std::string& name) {
    dir = fs::path(CREEPDEM_BINARY_DIR) / "test_output_tmp" / fmt::format("{}-{}", name, ::getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string operator/(const std::string& f) const { return (dir / f).string(); }
  size_t entries() const { return size_t(std::distance(fs::directory_iterator(dir), fs::directory_iterator())); }
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Five spheres, two walls, a pair list with active, inactive, bonded and wall contacts.
World small_world() {
  World w;
  const double r[5] = {1e-3, 1.5e-3, 0.8e-3, 2e-3, 1.2e-3};
  for (int p = 0; p < 5; ++p) {
    const int32_t id = w.particles.add_sphere(Vec3(0.001 * p + 1e-5 / 3.0, -0.002 * p, 0.1 + p * 1e-4), r[p],
                                              2650.0, p % 2 ? creepdem::kMortar : creepdem::kAggregate, p / 2);
    w.particles.vel[id] = Vec3(0.1 * p, -0.3 / (p + 1), 1e-7 * p);
  }
  w.particles.clump[3] = 0, w.particles.clump[4] = 0;
  w.walls.resize(2);
  w.walls[0].name = "bottom", w.walls[0].point = Vec3(0, 0, 0), w.walls[0].normal = Vec3::UnitZ();
  w.walls[1].name = "top", w.walls[1].point = Vec3(0, 0, 0.2), w.walls[1].normal = -Vec3::UnitZ();
  w.walls[1].force = Vec3(0, 0, 12.5);
  w.pairs.resize(6);
  const int32_t i[6] = {0, 1, 2, 0, 3, 4}, j[6] = {1, 2, 3, 4, -1, -2};
  const uint8_t flags[6] = {creepdem::kActive, creepdem::kActive | creepdem::kBonded, 0, creepdem::kActive,
                            creepdem::kActive, creepdem::kActive};
  for (size_t k = 0; k < 6; ++k) {
    w.pairs.i[k] = i[k], w.pairs.j[k] = j[k], w.pairs.flags[k] = flags[k];
    w.pairs.fn[k] = 10.0 * (k + 1) + 1.0 / 3.0;
    w.pairs.fs[k] = Vec3(0.1 * k, -0.2 * k, 1.0 / (k + 7));
    w.pairs.normal[k] = Vec3(1, 2, 2 + double(k)).normalized();
    w.pairs.overlap[k] = 1e-6 * (k + 1) - (k == 1 ? 3e-6 : 0);
  }
  w.time = 0.125;
  w.step_count = 125000;
  return w;
}

const size_t kActiveIndex[5] = {0, 1, 3, 4, 5};  // pairs of small_world() with kActive

// ---- HDF5 read-back helpers (plain C API, as an external reader would) ----

struct H5File {
  hid_t id;
  explicit H5File(const std::string& path) : id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {
    BOOST_REQUIRE_MESSAGE(id >= 0, "cannot open " << path);
  }
  ~H5File() { H5Fclose(id); }
};

template <class T>
std::vector<T> read_dataset(hid_t file, const std::string& name, hid_t mem_type, std::vector<hsize_t>* dims_out) {
  hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  BOOST_REQUIRE_MESSAGE(d >= 0, "missing dataset " << name);
  hid_t s = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(s);
  std::vector<hsize_t> dims(size_t(std::max(rank, 0)));
  H5Sget_simple_extent_dims(s, dims.data(), nullptr);
  hsize_t n = 1;
  for (hsize_t x : dims) n *= x;
  std::vector<T> v(n);
  if (n > 0) BOOST_REQUIRE(H5Dread(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0);
  H5Sclose(s), H5Dclose(d);
  if (dims_out) *dims_out = dims;
  return v;
}

std::vector<double> read_doubles(hid_t f, const std::string& name, std::vector<hsize_t>* dims = nullptr) {
  return read_dataset<double>(f, name, H5T_NATIVE_DOUBLE, dims);
}

std::string read_string_attribute(hid_t file, const std::string& object, const std::string& name) {
  hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  BOOST_REQUIRE_MESSAGE(a >= 0, "missing attribute " << object << "@" << name);
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);  // HDF5 does not convert between character sets
  char* text = nullptr;
  BOOST_REQUIRE(H5Aread(a, t, &text) >= 0);
  std::string out = text ? text : "";
  H5free_memory(text);
  H5Tclose(t), H5Aclose(a);
  return out;
}

template <class T>
T read_scalar_attribute(hid_t file, const std::string& object, const std::string& name, hid_t mem_type) {
  hid_t a = H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
  BOOST_REQUIRE_MESSAGE(a >= 0, "missing attribute " << object << "@" << name);
  T v{};
  BOOST_REQUIRE(H5Aread(a, mem_type, &v) >= 0);
  H5Aclose(a);
  return v;
}

// ---- VTK parsing helpers ----

// Values of the <DataArray Name="name"> in an ASCII VTK XML file.
std::vector<double> vtk_array(const std::string& xml, const std::string& name, int* components = nullptr) {
  const std::regex re("<DataArray type=\"[A-Za-z0-9]+\" Name=\"" + name +
                      "\" NumberOfComponents=\"([0-9]+)\" format=\"ascii\">([^<]*)</DataArray>");
  std::smatch m;
  BOOST_REQUIRE_MESSAGE(std::regex_search(xml, m, re), "no DataArray " << name);
  if (components) *components = std::stoi(m[1]);
  std::istringstream in(m[2].str());
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

long vtk_piece_count(const std::string& xml, const std::string& attribute) {
  std::smatch m;
  BOOST_REQUIRE(std::regex_search(xml, m, std::regex(attribute + "=\"([0-9]+)\"")));
  return std::stol(m[1]);
}

}  // namespace

BOOST_AUTO_TEST_CASE(atomic_text_write_replaces_and_leaves_no_temporary) {
  TempDir d("atomic_text");
  const std::string path = d / "notes.txt";
  creepdem::write_text_atomic(path, "first\n");
  creepdem::write_text_atomic(path, "second version\n");
  BOOST_TEST(read_text(path) == "second version\n");
  BOOST_TEST(d.entries() == 1u);  // only the final file, no .tmp left over
}

BOOST_AUTO_TEST_CASE(atomic_path_commit_and_discard) {
  TempDir d("atomic_path");
  const std::string path = d / "out.bin";
  {
    creepdem::AtomicPath a(path);
    BOOST_TEST(fs::exists(a.tmp()));
    BOOST_TEST(fs::path(a.tmp()).parent_path() == fs::path(path).parent_path());
    std::ofstream(a.tmp()) << "abandoned";
  }
  BOOST_TEST(!fs::exists(path));
  BOOST_TEST(d.entries() == 0u);
  {
    creepdem::AtomicPath a(path);
    std::ofstream(a.tmp()) << "kept";
    a.commit();
    BOOST_TEST(a.committed());
  }
  BOOST_TEST(read_text(path) == "kept");
  BOOST_TEST(d.entries() == 1u);
}

BOOST_AUTO_TEST_CASE(timeseries_roundtrip_exact) {
  TempDir d("series");
  const std::string path = d / "run.h5";
  const size_t rows = 1000;
  auto value = [](size_t r, int c) { return c == 0 ? 1e-4 * r : std::sin(0.01 * r * c) * std::pow(10.0, c) + 1.0 / 3.0; };
  {
    creepdem::ResultsFile f(path, {.block_rows = 64, .deflate = 0});
    BOOST_TEST(f.add_series("axial_stress", "Pa") == 1);
    BOOST_TEST(f.add_series("axial_strain", "1") == 2);
    BOOST_TEST(f.add_series("kinetic_energy", "J") == 3);
    f.set_run_attributes({{"version", "0.1.0"}, {"config", "creep.yaml"}});
    // Pieces of every kind: single rows (initializer list and vector), blocks not aligned to the chunking.
    size_t r = 0;
    for (; r < 10; ++r) f.append_row({value(r, 0), value(r, 1), value(r, 2), value(r, 3)});
    for (; r < 77; ++r) f.append_row(std::vector<double>{value(r, 0), value(r, 1), value(r, 2), value(r, 3)});
    f.flush();
    for (size_t block : {1u, 200u, 5u, 500u}) {
      std::vector<double> v;
      for (size_t b = 0; b < block && r < rows; ++b, ++r)
        for (int c = 0; c < 4; ++c) v.push_back(value(r, c));
      f.append_rows(v.data(), v.size() / 4);
    }
    for (; r < rows; ++r) f.append_row({value(r, 0), value(r, 1), value(r, 2), value(r, 3)});
    BOOST_TEST(f.rows() == rows);
    BOOST_TEST(!fs::exists(path));  // not yet committed
    f.close();
  }
  BOOST_TEST(d.entries() == 1u);
  H5File h(path);
  const char* names[4] = {"time", "axial_stress", "axial_strain", "kinetic_energy"};
  const char* units[4] = {"s", "Pa", "1", "J"};
  for (int c = 0; c < 4; ++c) {
    std::vector<hsize_t> dims;
    const auto v = read_doubles(h.id, std::string("/timeseries/") + names[c], &dims);
    BOOST_REQUIRE(dims.size() == 1u);
    BOOST_REQUIRE(dims[0] == rows);
    size_t mismatches = 0;
    for (size_t k = 0; k < rows; ++k) mismatches += v[k] != value(k, c);
    BOOST_TEST(mismatches == 0u, names[c]);
    BOOST_TEST(read_string_attribute(h.id, std::string("/timeseries/") + names[c], "unit") == units[c]);
  }
  BOOST_TEST(read_string_attribute(h.id, "/run", "config") == "creep.yaml");
  BOOST_TEST(read_string_attribute(h.id, "/units", "axial_stress") == "Pa");
}

BOOST_AUTO_TEST_CASE(timeseries_rejects_bad_rows_and_late_columns) {
  TempDir d("series_errors");
  creepdem::ResultsFile f(d / "run.h5");
  f.add_series("axial_stress", "Pa");
  BOOST_CHECK_THROW(f.add_series("axial_stress", "Pa"), creepdem::Error);
  BOOST_CHECK_THROW(f.add_series("a/b", "Pa"), creepdem::Error);
  BOOST_CHECK_THROW(f.append_row({1.0, 2.0, 3.0}), creepdem::Error);
  f.append_row({0.0, 1.0});
  BOOST_CHECK_THROW(f.add_series("late", "m"), creepdem::Error);
  BOOST_TEST(f.rows() == 1u);
}

BOOST_AUTO_TEST_CASE(snapshot_roundtrip_exact) {
  TempDir d("snapshot");
  const std::string path = d / "run.h5";
  World w = small_world();
  for (int z : {0, 4}) {  // uncompressed and shuffle+gzip must read back the same
    {
      creepdem::ResultsFile f(path, {.block_rows = 1024, .deflate = z});
      BOOST_TEST(f.write_snapshot(w) == 0);
      w.time += 0.5, w.particles.pos[2].z() += 1e-3;
      BOOST_TEST(f.write_snapshot(w) == 1);
      f.close();
      w.time -= 0.5, w.particles.pos[2].z() -= 1e-3;
    }
    H5File h(path);
    const std::string g = "/snapshots/000001";
    BOOST_TEST(read_scalar_attribute<double>(h.id, g, "time", H5T_NATIVE_DOUBLE) == 0.625);
    BOOST_TEST(read_scalar_attribute<int64_t>(h.id, g, "step", H5T_NATIVE_INT64) == 125000);
    BOOST_TEST(read_scalar_attribute<int64_t>(h.id, g, "contact_count", H5T_NATIVE_INT64) == 5);
    std::vector<hsize_t> dims;
    const auto pos = read_doubles(h.id, g + "/particles/position", &dims);
    BOOST_REQUIRE((dims == std::vector<hsize_t>{5, 3}));
    for (size_t p = 0; p < 5; ++p)
      for (int c = 0; c < 3; ++c)
        BOOST_TEST(pos[3 * p + c] == w.particles.pos[p][c] + (p == 2 && c == 2 ? 1e-3 : 0.0));
    const auto first = read_doubles(h.id, "/snapshots/000000/particles/position");
    BOOST_TEST(first[3 * 2 + 2] == w.particles.pos[2].z());
    const auto vel = read_doubles(h.id, g + "/particles/velocity");
    BOOST_TEST(vel[3 * 4 + 1] == w.particles.vel[4].y());
    const auto radius = read_doubles(h.id, g + "/particles/radius");
    BOOST_TEST(radius == w.particles.radius, boost::test_tools::per_element());
    const auto mass = read_doubles(h.id, g + "/particles/mass");
    BOOST_TEST(mass == w.particles.mass, boost::test_tools::per_element());
    const auto phase = read_dataset<uint8_t>(h.id, g + "/particles/phase", H5T_NATIVE_UINT8, nullptr);
    BOOST_TEST(phase == w.particles.phase, boost::test_tools::per_element());
    const auto clump = read_dataset<int32_t>(h.id, g + "/particles/clump", H5T_NATIVE_INT32, nullptr);
    BOOST_TEST(clump == w.particles.clump, boost::test_tools::per_element());
    const auto group = read_dataset<int32_t>(h.id, g + "/particles/group", H5T_NATIVE_INT32, nullptr);
    BOOST_TEST(group == w.particles.group, boost::test_tools::per_element());
    BOOST_TEST(read_string_attribute(h.id, g + "/particles/velocity", "unit") == "m/s");

    const auto pair = read_dataset<int32_t>(h.id, g + "/contacts/pair", H5T_NATIVE_INT32, &dims);
    BOOST_REQUIRE((dims == std::vector<hsize_t>{5, 2}));
    const auto fn = read_doubles(h.id, g + "/contacts/normal_force");
    const auto fs_ = read_doubles(h.id, g + "/contacts/shear_force", &dims);
    BOOST_REQUIRE((dims == std::vector<hsize_t>{5, 3}));
    const auto normal = read_doubles(h.id, g + "/contacts/normal");
    const auto overlap = read_doubles(h.id, g + "/contacts/overlap");
    const auto bonded = read_dataset<uint8_t>(h.id, g + "/contacts/bonded", H5T_NATIVE_UINT8, nullptr);
    for (size_t c = 0; c < 5; ++c) {
      const size_t k = kActiveIndex[c];
      BOOST_TEST(pair[2 * c] == w.pairs.i[k]);
      BOOST_TEST(pair[2 * c + 1] == w.pairs.j[k]);
      BOOST_TEST(fn[c] == w.pairs.fn[k]);
      BOOST_TEST(overlap[c] == w.pairs.overlap[k]);
      BOOST_TEST(int(bonded[c]) == (k == 1 ? 1 : 0));
      for (int a = 0; a < 3; ++a) {
        BOOST_TEST(fs_[3 * c + a] == w.pairs.fs[k][a]);
        BOOST_TEST(normal[3 * c + a] == w.pairs.normal[k][a]);
      }
    }
    const auto wall_force = read_doubles(h.id, g + "/walls/force");
    BOOST_TEST(wall_force.size() == 6u);
    BOOST_TEST(wall_force[5] == 12.5);
  }
}

BOOST_AUTO_TEST_CASE(empty_world_snapshot) {
  TempDir d("empty");
  const std::string path = d / "run.h5";
  {
    creepdem::ResultsFile f(path);
    World w;
    f.write_snapshot(w);
    f.close();
  }
  H5File h(path);
  std::vector<hsize_t> dims;
  read_doubles(h.id, "/snapshots/000000/particles/position", &dims);
  BOOST_TEST((dims == std::vector<hsize_t>{0, 3}));
  read_dataset<int32_t>(h.id, "/snapshots/000000/contacts/pair", H5T_NATIVE_INT32, &dims);
  BOOST_TEST((dims == std::vector<hsize_t>{0, 2}));
}

BOOST_AUTO_TEST_CASE(uncommitted_results_leave_nothing) {
  TempDir d("uncommitted");
  const std::string path = d / "run.h5";
  std::string tmp;
  {
    creepdem::ResultsFile f(path);
    tmp = f.tmp_path();
    f.add_series("axial_strain", "1");
    for (int r = 0; r < 3000; ++r) f.append_row({r * 1.0, r * 2.0});
    f.write_snapshot(small_world());
    BOOST_TEST(fs::exists(tmp));
    BOOST_TEST(!fs::exists(path));
  }  // destroyed without close(), as when an exception unwinds the run
  BOOST_TEST(!fs::exists(path));
  BOOST_TEST(!fs::exists(tmp));
  BOOST_TEST(d.entries() == 0u);
}

BOOST_AUTO_TEST_CASE(close_replaces_an_existing_file) {
  TempDir d("replace");
  const std::string path = d / "run.h5";
  creepdem::write_text_atomic(path, "old");
  creepdem::ResultsFile f(path);
  f.append_row({42.0});
  BOOST_TEST(read_text(path) == "old");  // the old file survives until the new one is complete
  f.close();
  BOOST_TEST(!f.is_open());
  BOOST_CHECK_THROW(f.append_row({1.0}), creepdem::Error);
  H5File h(path);
  BOOST_TEST(read_doubles(h.id, "/timeseries/time") == std::vector<double>{42.0}, boost::test_tools::per_element());
}

// The message must name the path the user gave, so a wrong output folder in a config is found at once.
void check_error_names(const std::function<void()>& write, const std::string& path) {
  try {
    write();
    BOOST_ERROR("no error writing " << path);
  } catch (const creepdem::Error& e) {
    BOOST_TEST(std::string(e.what()).find(path) != std::string::npos, e.what());
  }
}

BOOST_AUTO_TEST_CASE(unwritable_destinations_raise_errors_naming_the_path) {
  TempDir d("unwritable");
  const World w = small_world();
  const std::string missing = d / "no_such_folder/run.h5";
  check_error_names([&] { creepdem::ResultsFile f(missing); }, missing);
  check_error_names([&] { creepdem::write_text_atomic(missing, "x"); }, missing);
  check_error_names([&] { creepdem::write_particles_vtk(d / "no_such_folder/p.vtp", w); },
                    d / "no_such_folder/p.vtp");
  // A regular file where a folder is expected: not writable, even for root.
  creepdem::write_text_atomic(d / "plain_file", "x");
  const std::string under_file = d / "plain_file/run.h5";
  check_error_names([&] { creepdem::ResultsFile f(under_file); }, under_file);
  if (::geteuid() != 0) {  // permission bits do not stop root
    fs::create_directory(d.dir / "readonly");
    fs::permissions(d.dir / "readonly", fs::perms::owner_read | fs::perms::owner_exec);
    const std::string ro = d / "readonly/run.h5";
    check_error_names([&] { creepdem::ResultsFile f(ro); }, ro);
    fs::permissions(d.dir / "readonly", fs::perms::owner_all);
  }
}

BOOST_AUTO_TEST_CASE(vtk_particles_parse) {
  TempDir d("vtk_particles");
  const World w = small_world();
  const std::string path = d / "particles_000000.vtp";
  creepdem::write_particles_vtk(path, w);
  const std::string xml = read_text(path);
  BOOST_TEST(vtk_piece_count(xml, "NumberOfPoints") == 5);
  BOOST_TEST(vtk_piece_count(xml, "NumberOfVerts") == 5);
  int comps = 0;
  const auto pos = vtk_array(xml, "position", &comps);
  BOOST_TEST(comps == 3);
  BOOST_REQUIRE(pos.size() == 15u);
  BOOST_TEST(pos[3 * 1 + 0] == w.particles.pos[1].x());  // round-trip formatting: exact
  const auto radius = vtk_array(xml, "radius");
  BOOST_TEST(radius == w.particles.radius, boost::test_tools::per_element());
  BOOST_TEST(vtk_array(xml, "velocity").size() == 15u);
  const auto clump = vtk_array(xml, "clump");
  BOOST_REQUIRE(clump.size() == 5u);
  BOOST_TEST(clump[3] == 0.0);
  BOOST_TEST(clump[0] == -1.0);
  BOOST_TEST(vtk_array(xml, "phase").size() == 5u);
  BOOST_TEST(vtk_array(xml, "offsets").back() == 5.0);
}

BOOST_AUTO_TEST_CASE(vtk_contacts_parse) {
  TempDir d("vtk_contacts");
  const World w = small_world();
  const std::string path = d / "contacts_000000.vtp";
  creepdem::write_contacts_vtk(path, w);
  const std::string xml = read_text(path);
  BOOST_TEST(vtk_piece_count(xml, "NumberOfLines") == 5);
  BOOST_TEST(vtk_piece_count(xml, "NumberOfPoints") == 10);
  const auto fn = vtk_array(xml, "normal_force");
  BOOST_REQUIRE(fn.size() == 5u);
  for (size_t c = 0; c < 5; ++c) BOOST_TEST(fn[c] == w.pairs.fn[kActiveIndex[c]]);
  const auto pts = vtk_array(xml, "position");
  BOOST_REQUIRE(pts.size() == 30u);
  // Contact 3 is particle 3 on the bottom wall (z = 0): its far end is the centre's foot on the plane.
  BOOST_TEST(pts[3 * 7 + 0] == w.particles.pos[3].x());
  BOOST_TEST(pts[3 * 7 + 2] == 0.0, boost::test_tools::tolerance(1e-15));
  BOOST_TEST(pts[3 * 1 + 1] == w.particles.pos[1].y());  // contact 0 ends at particle 1
  const auto wall = vtk_array(xml, "wall");
  BOOST_TEST(wall[3] == 0.0);
  BOOST_TEST(wall[4] == 1.0);
  BOOST_TEST(wall[0] == -1.0);
}

BOOST_AUTO_TEST_CASE(pvd_collection_lists_every_snapshot) {
  TempDir d("pvd");
  const std::string path = d / "particles.pvd";
  creepdem::write_pvd(path, {{0.0, "p_000000.vtp"}, {0.25, "p_000001.vtp"}, {0.5, "a&b.vtp"}});
  const std::string xml = read_text(path);
  const std::regex entry("<DataSet timestep=\"([^\"]+)\" group=\"\" part=\"0\" file=\"([^\"]+)\"/>");
  std::vector<std::string> times, files;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), entry); it != std::sregex_iterator(); ++it)
    times.push_back((*it)[1]), files.push_back((*it)[2]);
  BOOST_REQUIRE(times.size() == 3u);
  BOOST_TEST(std::stod(times[1]) == 0.25);
  BOOST_TEST(files[2] == "a&amp;b.vtp");
}

// Size and write time of a 100k-particle / 300k-contact snapshot (reported, not asserted on time):
// ./test_output --run_test=large_snapshot_size --log_level=message
BOOST_AUTO_TEST_CASE(large_snapshot_size) {
  TempDir d("large");
  World w;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 0.1);
  const size_t np = 100000, nc = 300000;
  for (size_t p = 0; p < np; ++p)
    w.particles.add_sphere(Vec3(u(rng), u(rng), u(rng)), 1e-3 + 0.01 * u(rng), 2650.0, uint8_t(p % 2), int32_t(p / 10));
  for (auto& v : w.particles.vel) v = Vec3(u(rng), u(rng), u(rng));
  w.pairs.resize(nc);
  for (size_t k = 0; k < nc; ++k) {
    w.pairs.i[k] = int32_t(k % np), w.pairs.j[k] = int32_t((k * 7919 + 1) % np);
    w.pairs.flags[k] = creepdem::kActive | (k % 3 == 0 ? creepdem::kBonded : 0);
    w.pairs.fn[k] = u(rng), w.pairs.fs[k] = Vec3(u(rng), u(rng), u(rng));
    w.pairs.normal[k] = Vec3(u(rng), u(rng), 1.0).normalized(), w.pairs.overlap[k] = 1e-3 * u(rng);
  }
  // Raw payload: particles 3+3+1+1 doubles + 1 + 4 + 4 bytes; contacts 2 int32 + 1+3+3+1 doubles + 1 byte.
  const double raw = np * (8.0 * 8 + 9) + nc * (8.0 + 8 * 8 + 1);
  for (int z : {0, 1}) {
    const std::string path = d / fmt::format("big_{}.h5", z);
    const auto t0 = std::chrono::steady_clock::now();
    creepdem::ResultsFile f(path, {.block_rows = 1024, .deflate = z});
    f.write_snapshot(w);
    f.close();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double bytes = double(fs::file_size(path));
    BOOST_TEST_MESSAGE(fmt::format("snapshot 100k particles / 300k contacts, deflate {}: {:.1f} MB (raw {:.1f} MB) "
                                   "in {:.3f} s",
                                   z, bytes / 1e6, raw / 1e6, seconds));
    if (z == 0) BOOST_TEST(bytes >= raw);            // every value is stored
    if (z == 0) BOOST_TEST(bytes <= raw * 1.01 + 1e5);  // and little else
    if (z == 1) BOOST_TEST(bytes < raw);             // the integer columns at least compress
  }
  const auto t0 = std::chrono::steady_clock::now();
  creepdem::write_particles_vtk(d / "big.vtp", w);
  creepdem::write_contacts_vtk(d / "big_contacts.vtp", w);
  BOOST_TEST_MESSAGE(fmt::format("VTK particles {:.1f} MB + contacts {:.1f} MB in {:.3f} s",
                                 double(fs::file_size(d / "big.vtp")) / 1e6,
                                 double(fs::file_size(d / "big_contacts.vtp")) / 1e6,
                                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()));
  BOOST_TEST(vtk_piece_count(read_text(d / "big.vtp"), "NumberOfPoints") == long(np));
}
