// ParaView snapshots: XML PolyData (.vtp, ASCII) of the particles and of the contact network, and a .pvd
// collection that strings snapshots into a time series. All files are written atomically.
//
// In ParaView: open the .pvd (or a .vtp), apply Glyph > Sphere with "Scale Array" = radius and scale factor
// 2 (the glyph sphere has radius 0.5) to see the spheres; colour contacts by normal_force.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace creepdem {

class World;

// Points = sphere centres (one vertex cell each); point data radius, phase, velocity, clump, group.
void write_particles_vtk(const std::string& path, const World& world);

// One line cell per active contact, from the centre of i to the centre of j (its periodic image when the
// box is periodic) or, for a wall contact, to the foot of the centre on the wall plane. Cell data:
// normal_force (N), shear_force (N, 3 components), overlap (m), bonded (0/1), wall (-1 or wall index).
void write_contacts_vtk(const std::string& path, const World& world);

// ParaView collection: one DataSet per (time, file) entry. `file` is written as given, so pass it relative
// to the .pvd's folder to keep the set relocatable.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries);

}  // namespace creepdem
