// VTK XML PolyData writers (see output_vtk.hpp). ASCII, with shortest round-trip number formatting so the
// values read back exactly; big runs should prefer the HDF5 snapshots and keep these for viewing.
#include <creepdem/atomic_file.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/output_vtk.hpp>
#include <creepdem/world.hpp>

#include <fmt/format.h>

#include <iterator>

namespace creepdem {
namespace {

using Buffer = fmt::memory_buffer;

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

void begin_polydata(Buffer& b, size_t points, size_t verts, size_t lines) {
  fmt::format_to(std::back_inserter(b),
                 "<?xml version=\"1.0\"?>\n"
                 "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
                 "<PolyData>\n"
                 "<Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" "
                 "NumberOfPolys=\"0\">\n",
                 points, verts, lines);
}

void end_polydata(Buffer& b) { fmt::format_to(std::back_inserter(b), "</Piece>\n</PolyData>\n</VTKFile>\n"); }

// One <DataArray> of `count` tuples; `value(k, b)` appends tuple k's components separated by spaces.
template <class F>
void data_array(Buffer& b, const char* type, const char* name, int components, size_t count, F value) {
  fmt::format_to(std::back_inserter(b), "<DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
                 type, name, components);
  for (size_t k = 0; k < count; ++k) {
    value(k, b);
    b.push_back('\n');
  }
  fmt::format_to(std::back_inserter(b), "</DataArray>\n");
}

void put_vec(Buffer& b, const Vec3& v) { fmt::format_to(std::back_inserter(b), "{} {} {}", v.x(), v.y(), v.z()); }

// Cells of `size` consecutive points each (vertices: 1, lines: 2).
void cells(Buffer& b, const char* tag, size_t count, int size) {
  fmt::format_to(std::back_inserter(b), "<{}>\n", tag);
  data_array(b, "Int64", "connectivity", 1, count, [&](size_t k, Buffer& o) {
    for (int s = 0; s < size; ++s) {
      if (s) o.push_back(' ');
      fmt::format_to(std::back_inserter(o), "{}", k * size + s);
    }
  });
  data_array(b, "Int64", "offsets", 1, count,
             [&](size_t k, Buffer& o) { fmt::format_to(std::back_inserter(o), "{}", (k + 1) * size); });
  fmt::format_to(std::back_inserter(b), "</{}>\n", tag);
}

void write_buffer(const std::string& path, const Buffer& b) { write_text_atomic(path, std::string_view(b.data(), b.size())); }

}  // namespace

void write_particles_vtk(const std::string& path, const World& world) {
  const Particles& P = world.particles;
  const size_t n = P.size();
  Buffer b;
  begin_polydata(b, n, n, 0);
  auto out = [](Buffer& o, auto v) { fmt::format_to(std::back_inserter(o), "{}", v); };
  fmt::format_to(std::back_inserter(b), "<Points>\n");
  data_array(b, "Float64", "position", 3, n, [&](size_t k, Buffer& o) { put_vec(o, P.pos[k]); });
  fmt::format_to(std::back_inserter(b), "</Points>\n");
  cells(b, "Verts", n, 1);
  fmt::format_to(std::back_inserter(b), "<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
  data_array(b, "Float64", "radius", 1, n, [&](size_t k, Buffer& o) { out(o, P.radius[k]); });
  data_array(b, "UInt8", "phase", 1, n, [&](size_t k, Buffer& o) { out(o, int(P.phase[k])); });
  data_array(b, "Float64", "velocity", 3, n, [&](size_t k, Buffer& o) { put_vec(o, P.vel[k]); });
  data_array(b, "Int32", "clump", 1, n, [&](size_t k, Buffer& o) { out(o, P.clump[k]); });
  data_array(b, "Int32", "group", 1, n, [&](size_t k, Buffer& o) { out(o, P.group[k]); });
  fmt::format_to(std::back_inserter(b), "</PointData>\n");
  end_polydata(b);
  write_buffer(path, b);
}

void write_contacts_vtk(const std::string& path, const World& world) {
  const Particles& P = world.particles;
  const PairList& pl = world.pairs;
  std::vector<size_t> active;
  for (size_t k = 0; k < pl.size(); ++k)
    if (pl.flags[k] & kActive) active.push_back(k);
  const size_t m = active.size();
  const Vec3 L = world.box.length();

  // The far end of contact k: j's centre (shifted to its periodic image) or the foot on the wall.
  auto far_end = [&](size_t k) -> Vec3 {
    const Vec3& xi = P.pos[pl.i[k]];
    if (pl.j[k] < 0) {
      const size_t wall = size_t(-pl.j[k] - 1);
      if (wall >= world.walls.size())
        throw Error(fmt::format("'{}': contact {} refers to wall {} of {}", path, k, wall, world.walls.size()));
      const Wall& w = world.walls[wall];
      return xi - (xi - w.point).dot(w.normal) * w.normal;
    }
    Vec3 xj = P.pos[pl.j[k]];
    if (world.box.enabled) xj += Vec3(pl.image[0][k] * L[0], pl.image[1][k] * L[1], pl.image[2][k] * L[2]);
    return xj;
  };

  Buffer b;
  begin_polydata(b, 2 * m, 0, m);
  auto out = [](Buffer& o, auto v) { fmt::format_to(std::back_inserter(o), "{}", v); };
  fmt::format_to(std::back_inserter(b), "<Points>\n");
  data_array(b, "Float64", "position", 3, 2 * m, [&](size_t p, Buffer& o) {
    const size_t k = active[p / 2];
    put_vec(o, p % 2 == 0 ? P.pos[pl.i[k]] : far_end(k));
  });
  fmt::format_to(std::back_inserter(b), "</Points>\n");
  cells(b, "Lines", m, 2);
  fmt::format_to(std::back_inserter(b), "<CellData Scalars=\"normal_force\">\n");
  data_array(b, "Float64", "normal_force", 1, m, [&](size_t c, Buffer& o) { out(o, pl.fn[active[c]]); });
  data_array(b, "Float64", "shear_force", 3, m, [&](size_t c, Buffer& o) { put_vec(o, pl.fs[active[c]]); });
  data_array(b, "Float64", "overlap", 1, m, [&](size_t c, Buffer& o) { out(o, pl.overlap[active[c]]); });
  data_array(b, "UInt8", "bonded", 1, m,
             [&](size_t c, Buffer& o) { out(o, (pl.flags[active[c]] & kBonded) ? 1 : 0); });
  data_array(b, "Int32", "wall", 1, m, [&](size_t c, Buffer& o) {
    const int32_t j = pl.j[active[c]];
    out(o, j < 0 ? -j - 1 : -1);
  });
  fmt::format_to(std::back_inserter(b), "</CellData>\n");
  end_polydata(b);
  write_buffer(path, b);
}

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries) {
  Buffer b;
  fmt::format_to(std::back_inserter(b),
                 "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                 "<Collection>\n");
  for (const auto& [time, file] : entries)
    fmt::format_to(std::back_inserter(b), "<DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n", time,
                   xml_escape(file));
  fmt::format_to(std::back_inserter(b), "</Collection>\n</VTKFile>\n");
  write_buffer(path, b);
}

}  // namespace creepdem
