// The simulation state and its time step: particles, clumps, walls, contacts, and the clock.
//
// Everything is SI. Particles are stored as a structure of arrays (one std::vector per field) so the
// hot loops stream through memory. Contacts live in a pair list built by the broad phase (neighbor.cpp)
// and carry their history across rebuilds; the force loop is in forces.cpp, the integrator in
// integrate.cpp, rigid clumps in clumps.cpp.
#pragma once
#include <creepdem/plugin_abi.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace creepdem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

enum Phase : uint8_t { kAggregate = 0, kMortar = 1, kPhaseCount = 2 };
const char* phase_name(int phase);

// Structure of arrays: particle p is element p of every vector.
struct Particles {
  std::vector<Vec3> pos, vel, force, omega, torque;
  std::vector<double> radius, mass, inertia;  // inertia: scalar moment of a free sphere, kg m^2
  std::vector<uint8_t> phase;
  std::vector<int32_t> group;  // user grouping (e.g. aggregate id); -1 none
  std::vector<int32_t> clump;  // clump index, or -1 for a free sphere
  std::vector<uint8_t> fixed;  // 1: not integrated (held in place)

  size_t size() const { return radius.size(); }
  // Adds a sphere of density rho; returns its index.
  int32_t add_sphere(const Vec3& x, double r, double rho, uint8_t phase, int32_t group = -1);
  // Removes the particles whose flag is set, compacting every array. Returns old->new index map (-1 removed).
  std::vector<int32_t> remove_if(const std::vector<uint8_t>& remove);
  void clear_forces();
};

// The particles divided among a team of threads for the passes over them (integration, the neighbour check, the
// contact masses): thread t of a team of nt takes list[start[t] .. start[t + 1]), in ascending order, when the
// division is for a team of that size; otherwise the index range [count t / nt, count (t + 1) / nt). Any
// division gives the same results (each particle's update is its own); World::particle_split's follows the
// force loop's, so that a particle's data stay in the caches of the core that sums its forces.
struct ParticleSplit {
  const uint32_t* start = nullptr;
  const uint32_t* list = nullptr;
  size_t threads = 0, count = 0;

  // Thread t's particles: particle(e) for e in [begin, end).
  struct Part {
    const uint32_t* list;
    size_t begin, end;
    size_t particle(size_t e) const { return list ? size_t(list[e]) : e; }
  };
  Part part(size_t t, size_t nt) const {
    if (list && nt == threads) return {list, start[t], start[t + 1]};
    return {nullptr, count * t / nt, count * (t + 1) / nt};
  }
};

// A rigid body made of overlapping member spheres (an irregular aggregate).
struct Clump {
  std::vector<int32_t> members;  // particle indices
  std::vector<Vec3> body_offsets;  // member centres in the body (principal) frame, relative to the centre of mass
  Vec3 pos = Vec3::Zero(), vel = Vec3::Zero(), omega = Vec3::Zero();  // centre of mass; world-frame angular velocity
  Quat orientation = Quat::Identity();  // body -> world
  double mass = 0;
  Vec3 inertia_principal = Vec3::Zero();  // principal moments, kg m^2
  Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
};

// Mass properties of a union of overlapping spheres.
struct MassProperties {
  double volume = 0, mass = 0;
  Vec3 centre = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();  // about the centre of mass, world axes
};
// Voxel integration of the union of spheres (no double counting of overlaps); `cells` per axis over the
// bounding box. The relative error of the inertia is O(1/cells); 128 cells give about 0.5%.
MassProperties union_mass_properties(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                     double density, int cells = 128);

// Servo control of a wall to a target normal stress (PFC-style): v = gain * (sigma - target), gain from the
// current stiffness of the contacts on the wall so the correction converges in a few steps.
struct Servo {
  bool active = false;
  double target_stress = 0;  // Pa, compressive > 0
  double area = 0;           // m^2 the stress acts on
  double relaxation = 0.5;   // fraction of the error corrected per step (0..1)
  double max_speed = 1.0;    // m/s cap on wall speed
};

// An infinite plane. Particles live on the side the normal points to.
struct Wall {
  std::string name;
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  Vec3 velocity = Vec3::Zero();  // prescribed, m/s (the servo overrides its normal component)
  Vec3 force = Vec3::Zero();     // total force the particles exert on the wall this step, N
  double stiffness = 0;          // sum of instantaneous normal stiffness of its contacts, N/m
  Servo servo;
  bool enabled = true;
};

// A contact model instance in use: a loaded plugin plus one or more parameter sets
// (several sets = per-contact heterogeneity, e.g. Weibull-distributed stiffness).
struct ContactModel {
  std::string name;
  const creepdem_plugin_info* info = nullptr;
  int history_size = 0;
  std::vector<int> tangent_slots;  // offsets of tangent-vector history entries
  std::vector<double> param_table;  // param_sets x param_count
  int param_count = 0;
  const double* params(uint32_t set) const { return param_table.data() + size_t(set) * param_count; }
  uint32_t add_param_set(const std::vector<double>& p);
  double kn0 = 0, ks0 = 0;  // stiffness of set 0 (for time steps)
  // The law's call for a block of contacts (plugin_abi.h), or null: then `compute`, one contact at a time.
  void (*compute_batch)(const double* const*, const creepdem_contact_input*, double* const*, creepdem_contact_output*,
                        int) = nullptr;
  // The law's call for a run of contacts as arrays (ABI 1.2), or null: then compute_batch.
  void (*compute_lanes)(const creepdem_contact_lanes*) = nullptr;
};

enum ContactFlags : uint8_t { kActive = 1, kBonded = 2 };
// In an incidence list (World, forces.cpp): the particle is the pair's j (the bit is above any pair index).
constexpr uint32_t kIncidenceJSide = 1u << 31;

// The pair list: candidate pairs within the skin, of which the active ones are contacts.
// j >= 0: particle-particle; j < 0: particle-wall with wall index -j-1.
struct PairList {
  std::vector<int32_t> i, j;
  std::vector<int8_t> image[3];    // periodic image of j relative to i (box lengths), particle pairs only
  std::vector<uint8_t> flags;
  std::vector<uint16_t> model;     // index into World::models
  std::vector<uint32_t> param_set;  // parameter set within the model
  std::vector<double> history;     // size() * history_stride
  std::vector<double> fn;          // normal force last step, N (> 0 compression)
  std::vector<Vec3> fs;            // shear force on i last step, N
  std::vector<Vec3> normal;        // unit normal last step
  std::vector<double> overlap;     // overlap last step, m (< 0: a bonded contact in tension)
  int history_stride = 0;
  size_t size() const { return i.size(); }
  double* hist(size_t k) { return history.data() + k * history_stride; }
  void resize(size_t n);
};

struct PeriodicBox {
  bool enabled = false;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  Vec3 length() const { return hi - lo; }
};

// A periodic box deformed at constant true strain rates (LAMMPS' `fix deform ... trate R remap x`): along each
// axis with a rate, the length is L0 exp(R (t - t0)) about the centre the box had at t0. At the end of every step
// the box takes the length for the World's time and every position (and clump centre) follows it in fractional
// coordinates; velocities are unchanged. Pairs keep their periodic images, so the pair list stays valid.
struct BoxDeformation {
  Vec3 rate = Vec3::Zero();  // 1/s per axis; 0: the axis keeps its length
  Vec3 lo0 = Vec3::Zero(), hi0 = Vec3::Zero();
  double t0 = 0;
  bool active() const { return (rate.array() != 0).any(); }
};

struct Settings {
  double dt = 1e-6;               // s
  double local_damping = 0.0;     // PFC local (non-viscous) damping coefficient, 0..1
  double skin = 0.0;              // m, Verlet skin; 0 = 10% of the mean diameter
  bool rotation = true;           // integrate rotations of free spheres
  Vec3 gravity = Vec3::Zero();    // m/s^2
  double mass_scale = 1.0;        // factor applied to all masses (reported; 1 = physical)
};

// Which model a new contact between two phases (or a phase and a wall) uses.
struct ContactAssignment {
  int model = -1;
  uint32_t param_set = 0;
};

class World {
 public:
  Particles particles;
  std::vector<Clump> clumps;
  std::vector<Wall> walls;
  std::vector<ContactModel> models;
  PairList pairs;
  PeriodicBox box;
  Settings settings;
  double time = 0;
  uint64_t step_count = 0;
  uint64_t neighbor_builds = 0;

  // Contact model per phase pair (symmetric) and per phase against walls.
  ContactAssignment particle_assign[kPhaseCount][kPhaseCount];
  ContactAssignment wall_assign[kPhaseCount];

  // Registers a model; returns its index. `params` must already be validated (resolve_params).
  int add_model(const creepdem_plugin_info* info, const std::vector<double>& params);
  void assign(int phase_a, int phase_b, int model, uint32_t param_set = 0);
  void assign_wall(int phase, int model, uint32_t param_set = 0);

  // Builds a clump from existing particles (members get clump id; mass properties by voxel integration).
  int add_clump(const std::vector<int32_t>& members, double density, int voxel_cells = 96);
  // Every clump at rest: its velocity and spin to zero, and so its members' (which follow the body).
  void stop_clumps();

  // One explicit step (advance(1)): kick, drift, rebuild pairs if needed, forces, kick, the box's deformation if set.
  void step();
  // `steps` steps, the same in every bit as as many step() calls, with each step's last kick and the next one's
  // first kick and drift in one pass over the particles (see integrate.cpp).
  void advance(uint64_t steps);
  // advance(steps), after first forces over a step of zero length if nothing has run yet.
  void run(uint64_t steps);
  // Deforms the periodic box from now on at true strain rates `rate` (1/s per axis; all zero: stops).
  void set_box_deformation(const Vec3& rate);
  const BoxDeformation& box_deformation() const { return box_deformation_; }
  // Forces for the current positions without advancing time (also called by step()).
  void compute_forces();
  // Rebuilds the pair list now (keeps contact history of pairs that remain).
  void rebuild_pairs();
  // Call after adding or removing particles or walls by hand: the next step rebuilds the pair list.
  // (Removing particles also needs remove_particles(), which remaps the pair list.)
  void invalidate_pairs() { pairs_valid_ = false, incidence_valid_ = false; }
  // Deletes particles (and their contacts and clump membership) whose flag is set.
  void remove_particles(const std::vector<uint8_t>& remove);
  double skin() const { return skin_; }

  // Marks every active particle-particle contact as bonded (the binder): it carries tension from now on.
  size_t bond_current_contacts();
  // Replaces the model of existing contacts from the phase assignment and resets their history.
  void reassign_contact_models();

  // Critical time step estimate: min over particles of sqrt(m / k_sum) (PFC's rule), with k_sum the summed
  // instantaneous stiffness of the particle's contacts (or a single contact's when it has none).
  double critical_timestep() const;
  // Scales every mass and inertia by `factor` (density scaling), accumulating settings.mass_scale.
  void scale_masses(double factor);

  // Diagnostics.
  size_t active_contacts() const;
  size_t active_particle_contacts() const;
  double kinetic_energy() const;
  // Particle p's mass as its contacts see it (the effective mass of a contact law's input): a clump member's is
  // its clump's.
  double contact_mass(size_t p) const {
    const int32_t c = particles.clump[p];
    return c >= 0 ? clumps[size_t(c)].mass : particles.mass[p];
  }
  double stored_energy() const;
  // Virial stress of the particle system (Pa) over `volume`, tensile-positive convention; pressure = -trace/3.
  // Its contact part is that of the last force evaluation (its forces at its branch vectors).
  Mat3 virial_stress(double volume) const;

  // On two or more threads, split the pair loop by the threads' measured speeds, so that a core slower than
  // the others (shared, throttled) gets fewer pairs. The forces are the same whatever the split (forces.cpp).
  // Not in Settings: it is not physics, and checkpoints store Settings as bytes.
  bool balance_threads = true;
  // On two or more threads, a thread out of work takes blocks of pairs from the back of the others' ranges, so
  // that a thread slowed down within a force evaluation (another process on its core) leaves work to the others.
  // Same forces either way.
  bool share_blocks = true;
  // A step's loops use a thread for each min_work_per_thread pairs and particles (together), one at least: on a
  // small specimen a second thread costs more than it brings, since every step waits at its barriers for the
  // slower thread (on this 2-core host, whose cores the hypervisor slows in turn). Hooke box slabs on 2 threads
  // against 1, 1,000 steps: 2,500 spheres 0.37-0.44 s against 0.16-0.22 s, 10,000 spheres (34,190 contacts)
  // 0.82 s against 0.79-0.80 s; the full 20,000 (68,410 contacts) 1.5-1.8x faster; creep_validation's default
  // specimen (7,859 particles), explicit loading: 38.2-38.7 s against 36.5-38.0 s. Same results either way.
  size_t min_work_per_thread = 16384;
  // From this many particles on (0: never), the pair list runs in the particles' cell order of each rebuild
  // instead of their index order (neighbor.cpp): a thread's range of the list is then a slab of the specimen,
  // and only particles near a slab's faces have pairs in two ranges (the continued sums of forces.cpp). Below
  // it, index order: the order the quick and default specimens were measured with. Same physics either way;
  // the sums' order, and so the last bits of a run, follow the list's order.
  size_t spatial_pair_order_from = 20000;
  // The threads a step's loops use: omp_get_max_threads(), fewer on a small specimen (min_work_per_thread).
  int step_threads() const;
  // The force loop's split among threads: each thread's fraction of the pair list (empty before the first
  // split), and how often it has been re-split to follow the threads' speeds (balance_threads).
  const std::vector<double>& thread_shares() const { return pair_shares_; }
  uint64_t thread_resplits() const { return pair_resplits_; }
  // The force loop works on the pair list in blocks of this many pairs (forces.cpp): its per-block costs (the
  // laws' calls, the vector loops' ends) spread over more contacts than at 64 (1,500 Hooke-box steps 8% less
  // time at 256 than at 64 on one thread and on two; 512 no faster), its working arrays ~140 KB a thread.
  static constexpr size_t kPairBlock = 256;
  // Blocks of kPairBlock pairs a thread took from another's range so far (share_blocks).
  uint64_t blocks_taken_over() const { return blocks_taken_over_; }
  // Whether the force loop calls the contact laws on arrays (every model has ABI 1.2's compute_lanes: the relative
  // motion and the histories in lanes), else on input structs (forces.cpp).
  bool lanes_force_loop() const;
  // Sets the fractions (one per thread, positive; normalised here) for the next force evaluation, e.g. to test
  // that any split gives the same forces (with balance_threads off, they stay; shares of another count than the
  // team's are replaced by an even split).
  void set_thread_shares(std::vector<double> shares);

 private:
  std::vector<Vec3> build_pos_;       // particle positions at the last rebuild
  std::vector<Vec3> build_wall_pos_;  // wall points at the last rebuild
  double skin_ = 0;
  bool pairs_valid_ = false;
  // Where each particle's and wall's force comes from, for the force loop's sums (forces.cpp): for particle p,
  // entries particle_incidence_[particle_incidence_start_[p] ...] are the pairs it is in, in pair order, each
  // as its pair index with kIncidenceJSide set when p is the pair's j; likewise for walls. Built from the pair
  // list when it has changed (incidence_valid_ false, or the sizes no longer match).
  std::vector<uint32_t> particle_incidence_start_, particle_incidence_;
  std::vector<uint32_t> wall_incidence_start_, wall_incidence_;
  size_t incidence_pairs_ = 0;
  bool incidence_valid_ = false;
  void build_incidence();
  // The split of the particles among the threads that the force loop's split of the sums implies (each thread
  // the particles whose sums it completes), or index ranges when there is none for this many particles.
  ParticleSplit particle_split() const;
  // Each particle's contact_mass, refilled by every force evaluation.
  std::vector<double> body_mass_;
  // The force loop's split of the sums for a team of split_threads_ (0: not yet split): per particle the
  // thread whose range of the pair list holds its first pair (it starts the particle's sum; a particle without
  // pairs: the thread of its index range), and the particles with pairs in a later range too, with the
  // incidence entry their sum goes on from after the loop, grouped by the thread whose range holds their last
  // pair (continued_start_, split_threads_ + 1 entries), which completes them after the loop. Each thread's
  // particles, grouped by thread (split_threads_ + 1 starts each): those it starts (first_owned_) and those it
  // completes (owned_: particle_split).
  std::vector<uint32_t> first_owner_;
  std::vector<uint32_t> continued_, continued_from_, continued_start_;
  std::vector<uint8_t> continued_flag_;
  std::vector<uint32_t> first_owned_start_, first_owned_, owned_start_, owned_;
  // Of each thread's particles those whose every pair lies in its range (enclosed_start_: split_threads_ + 2
  // starts): once its range is through, no other thread reads them, and a pass after the forces may move them.
  std::vector<uint32_t> enclosed_start_, enclosed_;
  std::vector<uint8_t> interior_blocks_;  // per block of the pair list: every side summed by its range's thread
  size_t split_threads_ = 0;
  void split_sums(size_t threads);
  bool split_sums_with_head(size_t threads, size_t head);  // false: a particle's pairs wrap past the head
  // Each thread's range of the pair list, as first blocks (split_threads_ + 1 entries, the last the block
  // count), made from pair_shares_ by split_sums. The shares follow the threads' speeds (blocks per second in
  // the pair loop over a window of evaluations; loop_seconds_ and loop_blocks_ the last evaluation's times and
  // blocks, its own and those taken from others' ranges): balance_split().
  // In a periodic box the last thread's range also holds the list's first head_blocks_ blocks, which it runs
  // first (split_block_start_[0] = head_blocks_): the spheres at the box's periodic face in the slowest axis of
  // the cell order have pairs at both ends of the list, and the last thread then holds both ends, so that each
  // thread completes the continued sums of one border between ranges instead of the last thread those of two.
  size_t head_blocks_ = 0;
  std::vector<size_t> split_block_start_;
  // The blocks of thread t's range (the head included for the last thread).
  size_t range_blocks(size_t t) const {
    return split_block_start_[t + 1] - split_block_start_[t] + (t + 1 == split_threads_ ? head_blocks_ : 0);
  }
  std::vector<double> pair_shares_, loop_seconds_, loop_blocks_, window_blocks_, window_seconds_;
  // Each thread's work after its pair loop (its sums and moves, waits excluded) in the last evaluation, summed
  // over the window; and the blocks a thread out of work leaves in another's range (thief * threads + victim).
  std::vector<double> tail_seconds_, window_tails_;
  std::vector<size_t> steal_keep_;
  int window_count_ = 0;
  uint64_t pair_resplits_ = 0, blocks_taken_over_ = 0;
  void balance_split();
  // Whether the pair list must be rebuilt; known_moved2: the particles' largest squared displacement since its
  // build, when the caller knows it (advance()'s pass between steps).
  bool needs_rebuild(const double* known_moved2 = nullptr) const;
  // A pass over one thread's particles (the Part), run by a force evaluation as soon as their sums are
  // complete, in its parallel region (advance(): the pass between two steps); it returns the part's largest
  // squared displacement since the pair list's build (0 when it does not track it).
  using PartPass = std::function<double(const ParticleSplit::Part&)>;
  // compute_forces(), then `after` (if given) over every particle; known_moved2 as for needs_rebuild;
  // same_masses: no particle's or clump's mass has changed since the last evaluation (advance() after its first),
  // so the contacts' masses need not be looked up again. Returns the largest of the passes' results (0 without
  // a pass).
  double evaluate_forces(const PartPass* after, const double* known_moved2, bool same_masses = false);
  void integrate_first_half();
  void integrate_second_half();
  // advance()'s work between two steps: the pass over the particles (track_moves: it returns their largest
  // squared displacement since the pair list's build), then the bodies, walls and box.
  PartPass between_steps_pass(bool track_moves);
  void bodies_between_steps();
  void first_half_of_bodies();
  void second_half_of_bodies();
  void deform_box();
  BoxDeformation box_deformation_;
  void update_walls();
  void sync_clump_members();
  void integrate_clump_rotations(double half_dt, bool drift);
  void accumulate_clump_forces();
  friend struct WorldTestAccess;
  friend struct CheckpointAccess;  // checkpoint.cpp: the private rebuild state, for a bit-identical resume
  friend class QuasiStaticSolver;
};

}  // namespace creepdem
