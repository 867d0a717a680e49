// Mass properties of a union of overlapping spheres by voxel integration: a voxel counts once however many
// spheres cover its centre, so overlaps are not double counted (a plain sum of sphere inertias would be).
#include <creepdem/errors.hpp>
#include <creepdem/world.hpp>

#include <algorithm>

namespace creepdem {

MassProperties union_mass_properties(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                     double density, int cells) {
  if (centres.empty() || centres.size() != radii.size()) throw Error("union_mass_properties: no spheres");
  Vec3 lo = centres[0], hi = centres[0];
  double rmax = 0;
  for (size_t s = 0; s < centres.size(); ++s) {
    lo = lo.cwiseMin(centres[s] - Vec3::Constant(radii[s]));
    hi = hi.cwiseMax(centres[s] + Vec3::Constant(radii[s]));
    rmax = std::max(rmax, radii[s]);
  }
  const double h = (hi - lo).maxCoeff() / cells;
  const int nx = int(std::ceil((hi.x() - lo.x()) / h)), ny = int(std::ceil((hi.y() - lo.y()) / h)),
            nz = int(std::ceil((hi.z() - lo.z()) / h));
  const double dv = h * h * h;
  double vol = 0;
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();  // sum of x x^T dv
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < ny; ++b)
      for (int c = 0; c < nz; ++c) {
        const Vec3 x = lo + h * Vec3(a + 0.5, b + 0.5, c + 0.5);
        bool inside = false;
        for (size_t s = 0; s < centres.size() && !inside; ++s)
          inside = (x - centres[s]).squaredNorm() <= radii[s] * radii[s];
        if (!inside) continue;
        vol += dv;
        first += dv * x;
        second += dv * x * x.transpose();
      }
  MassProperties mp;
  mp.volume = vol;
  mp.mass = density * vol;
  mp.centre = first / vol;
  // Inertia about the centre: rho * integral(|r|^2 I - r r^T) with r = x - centre.
  const Mat3 cov = second - vol * mp.centre * mp.centre.transpose();
  mp.inertia = density * (cov.trace() * Mat3::Identity() - cov);
  return mp;
}

}  // namespace creepdem
