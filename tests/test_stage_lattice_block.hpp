// A small test specimen for the contact/loading stage tests, built directly in a StageHost's World: a block
// of equal spheres on a face-centred cubic lattice, squeezed slightly so each sphere overlaps its 12 nearest
// neighbours (those become the bonded contacts), with the six walls of the specimen box as the clumps stage
// names them. The top and bottom platens just touch the end layers (overlap 1 nm); the side walls stand clear.
// Writes the blackboard keys the stages read: "box", "mortar_diameter", "densities", "specimen_height".
#pragma once
#include <creepdem/stage_host.hpp>

#include <algorithm>
#include <cmath>
#include <functional>

namespace test_block {

struct Block {
  double lx = 0, ly = 0, h0 = 0;  // nominal cross-section (lattice periods) and platen gap, m
  size_t spheres = 0;
};

// nx, ny, nz cubic cells of 4 spheres of diameter d; phase_of(position) picks each sphere's phase (default
// mortar). `squeeze` is the relative overlap of nearest neighbours.
inline Block fcc_block(creepdem::StageHost& host, int nx, int ny, int nz, double d = 1e-3, double rho = 2300.0,
                       const std::function<int(const creepdem::Vec3&)>& phase_of = {}, double squeeze = 1e-3) {
  using creepdem::Vec3;
  auto& W = host.world;
  const double r = 0.5 * d, a = d * (1.0 - squeeze) * std::sqrt(2.0);
  const Vec3 basis[4] = {Vec3(0, 0, 0), Vec3(0.5, 0.5, 0), Vec3(0.5, 0, 0.5), Vec3(0, 0.5, 0.5)};
  double zmin = 1e300, zmax = -1e300;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const Vec3& b : basis) {
          const Vec3 x = (Vec3(i, j, k) + b) * a + Vec3::Constant(0.25 * a);
          const int phase = phase_of ? phase_of(x) : 1;
          W.particles.add_sphere(x, r, rho, uint8_t(phase));
          zmin = std::min(zmin, x.z()), zmax = std::max(zmax, x.z());
        }
  const double touch = 1e-9;
  auto wall = [&](const char* name, Vec3 p, Vec3 n) {
    creepdem::Wall w;
    w.name = name, w.point = p, w.normal = n;
    W.walls.push_back(w);
  };
  Block b;
  b.lx = nx * a, b.ly = ny * a, b.spheres = W.particles.size();
  const double bottom = zmin - r + touch, top = zmax + r - touch;
  b.h0 = top - bottom;
  wall("bottom", Vec3(0, 0, bottom), Vec3::UnitZ());
  wall("top", Vec3(0, 0, top), -Vec3::UnitZ());
  wall("xmin", Vec3(-2 * d, 0, 0), Vec3::UnitX());
  wall("xmax", Vec3(b.lx + 2 * d, 0, 0), -Vec3::UnitX());
  wall("ymin", Vec3(0, -2 * d, 0), Vec3::UnitY());
  wall("ymax", Vec3(0, b.ly + 2 * d, 0), -Vec3::UnitY());
  W.invalidate_pairs();
  host.arrays["box"] = {b.lx, b.ly, b.h0};
  host.arrays["mortar_diameter"] = {d};
  host.arrays["densities"] = {2650.0, rho};
  host.arrays["specimen_height"] = {b.h0};
  return b;
}

}  // namespace test_block
