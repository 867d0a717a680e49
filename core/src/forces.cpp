// The force loop: for every pair in the list, contact geometry and relative motion, the contact law
// (a plugin, called through its C table), and the forces and torques on both sides.
//
// One parallel pass over the pair list (OpenMP, static schedule over blocks of World::kPairBlock pairs). Per block:
//   1. geometry: distance, overlap and normal of every pair; contacts and non-contacts are listed apart by
//      index arithmetic, not a branch (whether two spheres touch is unpredictable, and a mispredicted branch
//      per pair cost a third of the loop);
//   2. non-contacts: no force, and a contact that has just ended forgets its history;
//   3. for every contact, the contact law's input (relative velocity at the contact point, effective mass); a new
//      contact's model and history; the tangent histories turned into the tangent plane;
//   4. the contact laws, one call per run of contacts of one model (ABI 1.1's batched call);
//   5. forces stored in the pair list (fn, fs, normal, overlap: what diagnostics read) and added to both sides.
// Short passes let the processor overlap the work of many contacts (square roots, divisions, the law's
// call) instead of running one long dependent chain per contact.
//
// The sums are the same at any thread count: every particle's force and torque is the chain of its pairs'
// terms added in pair order, as one thread adds them. Each thread takes a contiguous range of the pair list and
// adds straight into the particle arrays for the particles whose first pair lies in its range. A particle with
// pairs in a later thread's range too (a few percent: the list is sorted by particle, in index order or, in a
// large world, in cell order: World::spatial_pair_order_from) gets those terms after the loop, from the stored
// pair forces, continuing its chain in pair order (the World's incidence lists); the walls' sums are taken after
// the loop the same way. So the forces, and every explicit run, are the same to the bit at any thread count.
// (Private per-thread sums added up after the loop made the forces, and so a specimen's packing, depend on the
// thread count.) Since any split gives the same sums, the ranges are sized by the threads' measured speeds
// (balance_split), so that a thread on a slower or shared core gets fewer pairs; and a thread out of work takes
// blocks from the back of another's range, storing their pairs' forces for that range's thread to add in pair
// order (BlockRange, apply_stored), so that a thread slowed down within one evaluation holds no one up. There is
// no barrier after the loop: once a thread's range is through, the particles whose pairs all lie in it are
// complete and read by no other thread, and advance()'s pass between steps moves them at once; its continued
// sums wait only for the earlier ranges they need. The shares allow for each thread's work after its loop, and a
// thread leaves as many blocks in another's range as the other does in that difference (balance_split). In a
// periodic box the last thread's range also holds the list's head, which it runs first: the spheres at the box's
// periodic face have pairs at both ends of the list, and with both ends in one range each thread completes the
// continued sums of one border. (With the head in the first range, the last thread completed those of both
// borders, after the first range was through: its work after the loop was twice the other's, 125 against 58 us a
// step on the Hooke box, and the first thread then idled at the step's end whatever the shares.)
// The passes over the particles (the integration, the neighbour check, the contact masses below) give each
// thread the particles whose sums it completes (World::particle_split): a particle's position, velocity, force
// and torque then stay in one core's caches from step to step, except at the ranges' borders. (Index ranges,
// which differ from the pair list's ranges by the particles near a border and across a periodic face, made the
// pair loop and the continued sums wait on lines held by the other core: 4% of a two-thread step.)
//
// The kernel reads raw arrays copied into locals (PairKernel) and works on plain 3-vectors held in registers:
// the contact law is an opaque call, after which the compiler must otherwise reload everything it cannot
// prove unchanged.
#include <creepdem/errors.hpp>
#include <creepdem/plugin_helper.hpp>  // CREEPDEM_LANES_CLONES
#include <creepdem/world.hpp>
#include <fmt/format.h>
#include <omp.h>

#include "counting_sort.hpp"
#include "small_angle.hpp"

#include <algorithm>
#include <atomic>
#include <memory>
#include <thread>
#include <utility>
#include <cmath>

namespace creepdem {

namespace {

struct V3 {
  double x, y, z;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline V3 load(const double* p) { return {p[0], p[1], p[2]}; }
inline void store(double* p, V3 v) { p[0] = v.x, p[1] = v.y, p[2] = v.z; }
inline void add_to(double* p, V3 v) { p[0] += v.x, p[1] += v.y, p[2] += v.z; }
inline void subtract_from(double* p, V3 v) { p[0] -= v.x, p[1] -= v.y, p[2] -= v.z; }

// Pairs per block (World::kPairBlock): the block's working arrays stay in the core's L2.
constexpr size_t kBlock = World::kPairBlock;

// On two or more threads: blocks a thread takes at once from the front of its own range.
constexpr size_t kOwnChunk = 4;
// The thread number of a kernel whose pairs are in no thread's sums (blocks taken from another thread's range):
// first_owner never equals it.
constexpr uint32_t kNoThread = UINT32_MAX;

// A spinning thread's hint to the processor (x86: PAUSE), while another thread finishes a block.
inline void pause() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// One thread's range of the pair list during a force evaluation, as a double-ended queue of blocks: its thread
// takes blocks from the front; a thread out of work takes them from the back, one at a time. The front and back
// are one atomic word, so every block is taken exactly once.
struct alignas(64) BlockRange {
  std::atomic<uint64_t> ends{0};  // front (low 32 bits) and back (high 32 bits), block indices

  void reset(size_t front, size_t back) {
    ends.store(uint64_t(front) | uint64_t(back) << 32, std::memory_order_relaxed);
  }
  // Takes up to `count` blocks from the front, or one from the back while at least `keep` are left:
  // [first, first + taken); false when empty (or too few for a take from the back).
  bool take(bool from_back, size_t count, size_t& first, size_t& taken, size_t keep = 1) {
    uint64_t v = ends.load(std::memory_order_relaxed);
    for (;;) {
      const uint64_t f = v & 0xffffffffu, b = v >> 32;
      if (f >= b || (from_back && b - f < keep)) return false;
      taken = from_back ? 1 : std::min<uint64_t>(count, b - f);
      first = from_back ? b - 1 : f;
      const uint64_t next = from_back ? (f | (b - 1) << 32) : ((f + taken) | b << 32);
      if (ends.compare_exchange_weak(v, next, std::memory_order_relaxed)) return true;
    }
  }
  // Where the blocks others took begin, once the range is empty (front = back).
  size_t taken_from() const { return size_t(ends.load(std::memory_order_relaxed) >> 32); }
};

// Turns m tangent vectors (hx, hy, hz)[e] in place: each kept in the tangent plane of normal (nx, ny, nz)[e] with
// its length unchanged, then turned about the normal by the twist angle (given as its cos and sin). A zero vector
// stays zero (its scale is 1), and a zero twist (cos 1, sin 0) leaves the projected vector exactly as it is. The
// root and division are taken for every vector and the result selected after (a vector without in-plane part
// keeps scale 1), so the loop has no branch and the compiler turns several vectors at once.
inline void turn_tangents(size_t m, double* __restrict hx, double* __restrict hy, double* __restrict hz,
                          const double* __restrict nx, const double* __restrict ny, const double* __restrict nz,
                          const double* __restrict cos_twist, const double* __restrict sin_twist) {
  for (size_t e = 0; e < m; ++e) {
    const double x = hx[e], y = hy[e], z = hz[e], ax = nx[e], ay = ny[e], az = nz[e];
    const double len2 = x * x + y * y + z * z;
    const double along = x * ax + y * ay + z * az;
    const double px = x - along * ax, py = y - along * ay, pz = z - along * az;
    const double now2 = px * px + py * py + pz * pz;
    const bool in_plane = now2 > 0;
    const double root = std::sqrt(len2 / (in_plane ? now2 : 1.0));
    const double scale = in_plane ? root : 1.0;
    const double vx = scale * px, vy = scale * py, vz = scale * pz;
    const double c = cos_twist[e], s = sin_twist[e];
    hx[e] = c * vx + s * (ay * vz - az * vy);
    hy[e] = c * vy + s * (az * vx - ax * vz);
    hz[e] = c * vz + s * (ax * vy - ay * vx);
  }
}

// Tangent history vectors waiting to be turned (pass 3), as arrays of x, y and z so that the turning vectorises.
// Each is kept in the current tangent plane with its length unchanged (the contact frame has rotated, the stored
// shear has not changed: objectivity under rigid rotation), then turned about the normal by the twist angle
// (given as its cos and sin).
struct TangentTurns {
  static constexpr size_t kCapacity = 2 * kBlock;
  double* slot[kCapacity];
  double hx[kCapacity], hy[kCapacity], hz[kCapacity];
  double nx[kCapacity], ny[kCapacity], nz[kCapacity];
  double cos_twist[kCapacity], sin_twist[kCapacity];
  size_t count = 0;

  void add(double* h, V3 n, double c, double s) {
    slot[count] = h;
    hx[count] = h[0], hy[count] = h[1], hz[count] = h[2];
    nx[count] = n.x, ny[count] = n.y, nz[count] = n.z;
    cos_twist[count] = c, sin_twist[count] = s;
    ++count;
  }

  // Turns the waiting vectors and writes them back.
  void turn() {
    const size_t m = count;
    turn_tangents(m, hx, hy, hz, nx, ny, nz, cos_twist, sin_twist);
    for (size_t e = 0; e < m; ++e) slot[e][0] = hx[e], slot[e][1] = hy[e], slot[e][2] = hz[e];
    count = 0;
  }
};

// The geometry pass's output for one block: the contacts (with normal and overlap) and the other pairs.
struct BlockGeometry {
  // Pass 1's working arrays: each pair's separation (then normal), sum of radii and overlap.
  struct Separations {
    double x[kBlock], y[kBlock], z[kBlock], reach[kBlock], overlap[kBlock];
  } apart;
  uint32_t contact[kBlock];
  V3 normal[kBlock];
  double overlap[kBlock];
  uint32_t separated[kBlock];
  size_t contacts = 0, separations = 0;
  // Passes 3 and 4 when every law takes the lanes call (ABI 1.2): each contact's law input and its law's output as
  // arrays (a structure of arrays), which the call takes as they are, and the contacts' histories.
  struct Lanes {
    double overlap[kBlock], rate[kBlock], nx[kBlock], ny[kBlock], nz[kBlock], svx[kBlock], svy[kBlock], svz[kBlock];
    double ri[kBlock], rj[kBlock], meff[kBlock], bonded[kBlock];
    double twist[kBlock], cos_twist[kBlock], sin_twist[kBlock];  // the bodies' mean spin about the normal over dt
    uint32_t param_set[kBlock];
    double fn[kBlock], fsx[kBlock], fsy[kBlock], fsz[kBlock];
    int status[kBlock];
  } lane;
  std::vector<double> history_lanes;  // a lanes call's history, value s of contact c at [s * kBlock + c]
  creepdem_contact_input input[kBlock];
  uint8_t assigned[kBlock];  // 0: no model assigned for this contact's phases (an error, reported after)
  creepdem_contact_output output[kBlock];
  const double* law_params[kBlock];  // each contact's parameter set and history, as the batched law call takes them
  double* law_history[kBlock];
  // Runs of consecutive contacts of one model, [run_start, run_end): one law call each.
  uint32_t run_start[kBlock], run_end[kBlock];
  uint16_t run_model[kBlock];
  uint8_t run_shared[kBlock];  // 1: all of the run's contacts have one parameter set
  size_t runs = 0;
  TangentTurns turns;

  // The runs built contact by contact (pass 3): a run goes on while the contacts are consecutive (an unassigned
  // contact ends it) and of one model. The run being extended ends at run_close (stored by the next run or
  // end_runs); run_set is its first contact's parameter set.
  size_t run_close = 0;
  uint32_t run_set = 0;
  void start_runs() { runs = 0, run_close = 0; }
  void add_to_run(size_t c, uint16_t model, uint32_t set) {
    if (runs == 0 || model != run_model[runs - 1] || c != run_close) {
      if (runs) run_end[runs - 1] = uint32_t(run_close);
      run_start[runs] = uint32_t(c), run_model[runs] = model, run_shared[runs] = 1, ++runs;
      run_set = set;
    } else if (set != run_set) {
      run_shared[runs - 1] = 0;
    }
    run_close = c + 1;
  }
  void end_runs() {
    if (runs) run_end[runs - 1] = uint32_t(run_close);
  }
};

// A contact's H history values copied between its row of the pair list (consecutive) and the block's lanes (value s
// at s * kBlock): H loads and stores for the strides the models have (1 to 12), where the loop over a run-time H
// was a sixth of the pair loop's instructions (callgrind, the Hooke box).
template <size_t kH>
inline void copy_history_fixed(const double* __restrict from, size_t from_step, double* __restrict to, size_t to_step) {
  for (size_t s = 0; s < kH; ++s) to[s * to_step] = from[s * from_step];
}
template <size_t... kHs>
inline void copy_history_for(size_t H, const double* from, size_t from_step, double* to, size_t to_step,
                             std::index_sequence<kHs...>) {
  if (!((H == kHs + 1 && (copy_history_fixed<kHs + 1>(from, from_step, to, to_step), true)) || ...))
    for (size_t s = 0; s < H; ++s) to[s * to_step] = from[s * from_step];
}
inline void history_to_lanes(const double* row, size_t H, double* lanes) {
  copy_history_for(H, row, 1, lanes, kBlock, std::make_index_sequence<12>{});
}
inline void history_from_lanes(const double* lanes, size_t H, double* row) {
  copy_history_for(H, lanes, kBlock, row, 1, std::make_index_sequence<12>{});
}

// The x, y, z of consecutive vectors as one array of doubles (Vec3 is three packed doubles).
inline double* xyz(Vec3* v) { return v ? v->data() : nullptr; }
inline double* xyz(std::vector<Vec3>& v) { return xyz(v.data()); }
inline const double* xyz(const std::vector<Vec3>& v) { return v.empty() ? nullptr : v.data()->data(); }

// Force on a pair's i: -fn n + fs (on j the opposite). The torque about either centre: the lever arm of the
// relative velocity (the radius less half the overlap: energy-consistent) crossed with fs.
inline V3 pair_force_on_i(double fn, V3 n, V3 s) { return -fn * n + s; }
// The velocity of a body's contact point at lever arm `arm` along the normal n (-arm for j's side): v + w x (arm n).
inline V3 point_velocity(V3 v, V3 w, double arm, V3 n) { return v + cross(w, arm * n); }
inline V3 pair_torque(double radius, double overlap, V3 n, V3 s) { return cross((radius - 0.5 * overlap) * n, s); }

// The World's arrays as the force loop reads and writes them.
struct PairKernel {
  // particles
  const double *x, *v, *w, *radius;
  const double* body_mass;  // a clump member's is its clump's
  const uint8_t* phase;
  // pairs
  const int32_t *pi, *pj;
  const int8_t* image[3];
  uint8_t* flags;
  uint16_t* model;
  uint32_t* param_set;
  double *history, *fn, *fs, *normal, *overlap;
  int H;
  double *F, *T;                // the particles' force and torque sums
  const uint32_t* first_owner;  // per particle: the thread whose range holds its first pair
  const uint8_t* interior;      // per block: every side of its pairs is summed by its range's thread
  uint32_t thread;              // this thread
  // the rest of the world
  const Wall* walls;
  const ContactModel* models;
  const ContactAssignment (*particle_assign)[kPhaseCount];
  const ContactAssignment* wall_assign;
  bool periodic;
  V3 L;
  double dt;
  int* unassigned;
  bool lanes;  // every model takes the lanes call (ABI 1.2): passes 3 and 4 on arrays (prepare_lanes, laws_lanes)

  // Pass 1: distance, overlap and normal of pairs [k0, k1); contacts are overlapping or bonded pairs. In loops of
  // their own: the separations gathered into the block's arrays and shifted to the periodic image (a loop that
  // vectorises), the roots and divisions of all of them in a loop without branches (which the compiler
  // vectorises: four square roots at once, where one pair after another waited on the divider), and the pairs
  // sorted into contacts and the rest. A wall's pair takes its own formula in the last loop (walls are few).
  void geometry(size_t k0, size_t k1, BlockGeometry& g) const {
    const double *X = x, *Rad = radius;
    const size_t m = k1 - k0;
    BlockGeometry::Separations& d = g.apart;
    for (size_t e = 0; e < m; ++e) {
      const size_t k = k0 + e;
      const int32_t i = pi[k], j = pj[k];
      const bool wall = j < 0;
      const size_t jj = wall ? size_t(i) : size_t(j);  // a wall's row is filled, then not read
      const V3 s = load(X + 3 * jj) - load(X + 3 * size_t(i));
      d.x[e] = s.x, d.y[e] = s.y, d.z[e] = s.z;
      d.reach[e] = Rad[i] + Rad[jj];
    }
    // The periodic images' shifts in a loop of their own, which vectorises (the image arrays are consecutive).
    if (periodic) {
      const int8_t *ix = image[0] + k0, *iy = image[1] + k0, *iz = image[2] + k0;
      for (size_t e = 0; e < m; ++e) {
        d.x[e] = d.x[e] + ix[e] * L.x, d.y[e] = d.y[e] + iy[e] * L.y, d.z[e] = d.z[e] + iz[e] * L.z;
      }
    }
    for (size_t e = 0; e < m; ++e) {
      const double sx = d.x[e], sy = d.y[e], sz = d.z[e];
      const double dist = std::sqrt(sx * sx + sy * sy + sz * sz);
      const bool apart = dist > 0;
      const double inv = 1.0 / (apart ? dist : 1.0);
      d.overlap[e] = d.reach[e] - dist;
      d.x[e] = apart ? inv * sx : 0.0, d.y[e] = apart ? inv * sy : 0.0, d.z[e] = apart ? inv * sz : 1.0;
    }
    size_t nc = 0, ns = 0;
    for (size_t e = 0; e < m; ++e) {
      const size_t k = k0 + e;
      V3 n = {d.x[e], d.y[e], d.z[e]};
      double ov = d.overlap[e];
      if (pj[k] < 0) {
        const Wall& wl = walls[-pj[k] - 1];
        const V3 wn = {wl.normal[0], wl.normal[1], wl.normal[2]};
        ov = Rad[pi[k]] - dot(load(X + 3 * size_t(pi[k])) - V3{wl.point[0], wl.point[1], wl.point[2]}, wn);
        n = -1.0 * wn;
      }
      // 0 or 1 by arithmetic, not a short-circuit (which the compiler would turn into a branch).
      const size_t touching = size_t(!(ov <= 0)) | size_t((flags[k] & kBonded) != 0);
      g.contact[nc] = uint32_t(k);
      g.normal[nc] = n;
      g.overlap[nc] = ov;
      nc += touching;
      g.separated[ns] = uint32_t(k);
      ns += 1 - touching;
    }
    g.contacts = nc, g.separations = ns;
  }

  // Pass 2: pairs apart carry no force; a contact that has just ended forgets its history.
  void separations(const BlockGeometry& g) const {
    for (size_t s = 0; s < g.separations; ++s) {
      const size_t k = g.separated[s];
      if (flags[k] & kActive) {
        flags[k] = 0;
        std::fill_n(history + k * H, H, 0.0);
      }
      fn[k] = 0;
      store(fs + 3 * k, {0, 0, 0});
    }
  }

  // A contact made this step: its model and parameter set from its phases' assignment, a fresh history (the law's
  // init_history, from its input `in`) and the active flag. False when no model is assigned for its phases (an
  // error, reported after the loop).
  bool start_contact(size_t k, int32_t i, int32_t j, uint8_t flag, const creepdem_contact_input& in) const {
    const ContactAssignment& a = j < 0 ? wall_assign[phase[i]] : particle_assign[phase[i]][phase[j]];
    if (a.model < 0) {
#pragma omp atomic write
      *unassigned = int(k) + 1;
      return false;
    }
    model[k] = uint16_t(a.model);
    param_set[k] = a.param_set;
    double* h = history + k * H;
    std::fill_n(h, H, 0.0);
    const ContactModel& m = models[a.model];
    m.info->contact->init_history(m.params(a.param_set), &in, h);
    flags[k] = flag | kActive;
    return true;
  }

  // Pass 3 for laws called on input structs, one loop over the block's contacts: the law's input (relative
  // velocity at the contact point, effective mass); a new contact's model and fresh history; the tangent histories
  // queued to be turned into the current tangent plane and by the bodies' twist (TangentTurns, after the loop: a
  // loop without branches that the compiler vectorises); and the law call's arguments, in runs of consecutive
  // contacts of one model. One loop, not one per job: each contact's indices, normal and flags are loaded once.
  void prepare(BlockGeometry& g) const {
    const double *Vel = v, *Om = w, *Rad = radius, *Mass = body_mass;
    const int32_t *I = pi, *J = pj;
    const uint8_t* Ph = phase;
    TangentTurns& t = g.turns;
    t.count = 0;
    g.start_runs();
    const size_t nc = g.contacts;
    for (size_t c = 0; c < nc; ++c) {
      const size_t k = g.contact[c];
      const int32_t i = I[k], j = J[k];
      const bool wall = j < 0;
      const uint8_t flag = flags[k];
      const V3 n = g.normal[c];
      const double ov = g.overlap[c];
      const double rj = wall ? 0.0 : Rad[j];
      const double ai = Rad[i] - 0.5 * ov;  // lever arms to the contact point
      const double aj = rj - 0.5 * ov;
      const double mi = Mass[i];
      // Velocity of j's contact point relative to i's: (v_j + w_j x (-aj n)) - (v_i + w_i x (ai n)).
      const V3 wi = load(Om + 3 * size_t(i));
      const V3 vi = point_velocity(load(Vel + 3 * size_t(i)), wi, ai, n);
      V3 vrel, spin = wi;
      double meff;
      if (!wall) {
        const double mj = Mass[j];
        const V3 wj = load(Om + 3 * size_t(j));
        meff = mi * mj / (mi + mj);
        vrel = point_velocity(load(Vel + 3 * size_t(j)), wj, -aj, n) - vi;
        spin = spin + wj;
      } else {
        meff = mi;
        const Vec3& vw = walls[-j - 1].velocity;
        vrel = V3{vw[0], vw[1], vw[2]} - vi;
      }
      const double vn = dot(vrel, n);
      creepdem_contact_input& in = g.input[c];
      in.dt = dt;
      in.overlap = ov;
      in.overlap_rate = -vn;
      store(in.normal, n);
      store(in.shear_velocity, vrel - vn * n);
      in.radius_i = Rad[i];
      in.radius_j = rj;
      in.mass_eff = meff;
      in.bonded = (flag & kBonded) ? 1 : 0;
      in.phase_pair = wall ? 100 + Ph[i] : Ph[i] * kPhaseCount + Ph[j];

      double* h = history + k * H;
      g.output[c] = creepdem_contact_output{};
      g.law_history[c] = h;
      if (!(flag & kActive) && !start_contact(k, i, j, flag, in)) {
        g.assigned[c] = 0;
        g.law_params[c] = nullptr;
        continue;
      }
      g.assigned[c] = 1;
      const uint16_t mk = model[k];
      const ContactModel& m = models[mk];
      g.law_params[c] = m.params(param_set[k]);
      g.add_to_run(c, mk, param_set[k]);

      if (m.tangent_slots.empty()) continue;
      // Twist: the bodies' mean spin about the normal turns the stored shear with them over the step
      // (projection into the plane alone misses rotation about the normal itself).
      double ct, st;
      small_angle_cos_sin(0.5 * dot(spin, n) * dt, ct, st);
      for (int off : m.tangent_slots) {
        if (t.count == TangentTurns::kCapacity) t.turn();
        t.add(h + off, n, ct, st);
      }
    }
    g.end_runs();
    t.turn();
  }

  // Pass 4 for laws called on input structs: every contact through its law, one call per run of consecutive
  // contacts of one model (a block is mostly one run), or one per contact for a plugin without the batched call.
  void laws(BlockGeometry& g) const {
    for (size_t r = 0; r < g.runs; ++r) {
      const size_t c = g.run_start[r], end = g.run_end[r];
      const ContactModel& m = models[g.run_model[r]];
      if (m.compute_batch) {
        m.compute_batch(g.law_params + c, g.input + c, g.law_history + c, g.output + c, int(end - c));
      } else {
        for (size_t b = c; b < end; ++b)
          m.info->contact->compute(g.law_params[b], &g.input[b], g.law_history[b], &g.output[b]);
      }
    }
  }

  // Pass 3a: every contact's relative motion in lanes: velocity of j's contact point relative to i's,
  // (v_j + w_j x (-aj n)) - (v_i + w_i x (ai n)) with the lever arms ai, aj (the radii less half the overlap),
  // its normal and shear parts, the effective mass, and the twist: the bodies' mean spin about the normal over the
  // step, with its cos and sin by their series. A loop without branches over arrays the compiler may take as not
  // overlapping (restrict), so that it computes four contacts at once, loading each side's values one lane at a
  // time. A contact with a wall is computed here as a particle against itself and redone by wall_motion.
  static void relative_motion(size_t nc, double dt, const double* __restrict Vel, const double* __restrict Om,
                              const double* __restrict Rad, const double* __restrict Mass,
                              const int32_t* __restrict I, const int32_t* __restrict J,
                              const uint32_t* __restrict contact, const V3* __restrict normal,
                              const double* __restrict overlap, BlockGeometry::Lanes& lane) {
    double *__restrict ov_out = lane.overlap, *__restrict rate = lane.rate, *__restrict nx = lane.nx,
           *__restrict ny = lane.ny, *__restrict nz = lane.nz, *__restrict svx = lane.svx, *__restrict svy = lane.svy,
           *__restrict svz = lane.svz, *__restrict ri_out = lane.ri, *__restrict rj_out = lane.rj,
           *__restrict meff = lane.meff, *__restrict twist = lane.twist, *__restrict cos_twist = lane.cos_twist,
           *__restrict sin_twist = lane.sin_twist;
    for (size_t c = 0; c < nc; ++c) {
      const size_t k = contact[c];
      const size_t i = size_t(I[k]), j = size_t(J[k] < 0 ? I[k] : J[k]);
      const V3 n = normal[c];
      const double ov = overlap[c];
      const double ri = Rad[i], rj = Rad[j];
      const double ai = ri - 0.5 * ov, aj = rj - 0.5 * ov;
      const double mi = Mass[i], mj = Mass[j];
      const V3 wi = {Om[3 * i], Om[3 * i + 1], Om[3 * i + 2]}, wj = {Om[3 * j], Om[3 * j + 1], Om[3 * j + 2]};
      const V3 vi = point_velocity(V3{Vel[3 * i], Vel[3 * i + 1], Vel[3 * i + 2]}, wi, ai, n);
      const V3 vrel = point_velocity(V3{Vel[3 * j], Vel[3 * j + 1], Vel[3 * j + 2]}, wj, -aj, n) - vi;
      const double vn = dot(vrel, n);
      const V3 sv = vrel - vn * n;
      ov_out[c] = ov, rate[c] = -vn, nx[c] = n.x, ny[c] = n.y, nz[c] = n.z;
      svx[c] = sv.x, svy[c] = sv.y, svz[c] = sv.z;
      ri_out[c] = ri, rj_out[c] = rj, meff[c] = mi * mj / (mi + mj);
      const double x = 0.5 * dot(wi + wj, n) * dt;
      twist[c] = x;
      small_angle_series(x, cos_twist[c], sin_twist[c]);
    }
  }

  // Pass 3a for a contact of particle i with wall w: the wall moves rigidly, the lever arm is i's alone.
  void wall_motion(BlockGeometry::Lanes& lane, size_t c, size_t i, const Wall& wall) const {
    const V3 n = {lane.nx[c], lane.ny[c], lane.nz[c]};
    const double ai = radius[i] - 0.5 * lane.overlap[c];
    const V3 wi = load(w + 3 * i);
    const V3 vi = point_velocity(load(v + 3 * i), wi, ai, n);
    const V3 vrel = V3{wall.velocity[0], wall.velocity[1], wall.velocity[2]} - vi;
    const double vn = dot(vrel, n);
    const V3 sv = vrel - vn * n;
    lane.rate[c] = -vn, lane.svx[c] = sv.x, lane.svy[c] = sv.y, lane.svz[c] = sv.z;
    lane.rj[c] = 0.0, lane.meff[c] = body_mass[i];
    lane.twist[c] = 0.5 * dot(wi, n) * dt;
  }

  // Contact c's input as one struct (the batched call's and init_history's form), from the lanes.
  creepdem_contact_input input_of(const BlockGeometry::Lanes& lane, size_t c, int32_t i, int32_t j) const {
    creepdem_contact_input in;
    in.dt = dt;
    in.overlap = lane.overlap[c];
    in.overlap_rate = lane.rate[c];
    in.normal[0] = lane.nx[c], in.normal[1] = lane.ny[c], in.normal[2] = lane.nz[c];
    in.shear_velocity[0] = lane.svx[c], in.shear_velocity[1] = lane.svy[c], in.shear_velocity[2] = lane.svz[c];
    in.radius_i = lane.ri[c];
    in.radius_j = lane.rj[c];
    in.mass_eff = lane.meff[c];
    in.bonded = lane.bonded[c] != 0.0 ? 1 : 0;
    in.phase_pair = j < 0 ? 100 + phase[i] : phase[i] * kPhaseCount + phase[j];
    return in;
  }

  // Pass 3 when every law takes the lanes call: the relative motion in lanes (relative_motion), then one loop over
  // the block's contacts for the rest: a contact with a wall's own motion; a new contact's model and fresh history;
  // the law call's arguments, in runs of consecutive contacts of one model (and whether a run has one parameter
  // set); and its history copied into the lanes.
  void prepare_lanes(BlockGeometry& g) const {
    const int32_t *I = pi, *J = pj;
    BlockGeometry::Lanes& lane = g.lane;
    const size_t nc = g.contacts;
    relative_motion(nc, dt, v, w, radius, body_mass, pi, pj, g.contact, g.normal, g.overlap, lane);
    g.start_runs();
    double* hl = g.history_lanes.data();
    for (size_t c = 0; c < nc; ++c) {
      const size_t k = g.contact[c];
      const int32_t i = I[k], j = J[k];
      const bool wall = j < 0;
      const uint8_t flag = flags[k];
      if (wall) wall_motion(lane, c, size_t(i), walls[-j - 1]);
      // Beyond its series' range the twist takes libm's cos and sin (never, at DEM steps).
      if (wall || std::abs(lane.twist[c]) >= kSmallAngleLimit)
        small_angle_cos_sin(lane.twist[c], lane.cos_twist[c], lane.sin_twist[c]);
      lane.bonded[c] = (flag & kBonded) ? 1.0 : 0.0;
      if (!(flag & kActive) && !start_contact(k, i, j, flag, input_of(lane, c, i, j))) {
        g.assigned[c] = 0;
        continue;
      }
      g.assigned[c] = 1;
      lane.param_set[c] = param_set[k];
      g.add_to_run(c, model[k], param_set[k]);
      // The history into the lanes here, where other work overlaps the wait for its cache line.
      history_to_lanes(history + k * H, size_t(H), hl + c);
    }
    g.end_runs();
  }

  // Pass 4 when every law takes the lanes call: per run of one model, its tangent histories turned in the lanes into
  // the current tangent plane and by the bodies' twist, and the law called on the lanes; then the histories
  // written back.
  void laws_lanes(BlockGeometry& g) const {
    BlockGeometry::Lanes& lane = g.lane;
    double* hl = g.history_lanes.data();
    for (size_t r = 0; r < g.runs; ++r) {
      const size_t c0 = g.run_start[r], c1 = g.run_end[r];
      const ContactModel& m = models[g.run_model[r]];
      for (int off : m.tangent_slots) {
        double* h0 = hl + size_t(off) * kBlock + c0;
        turn_tangents(c1 - c0, h0, h0 + kBlock, h0 + 2 * kBlock, lane.nx + c0, lane.ny + c0, lane.nz + c0,
                      lane.cos_twist + c0, lane.sin_twist + c0);
      }
      std::fill(lane.status + c0, lane.status + c1, 0);
      creepdem_contact_lanes l;
      l.count = int(c1 - c0);
      l.dt = dt;
      l.param_table = m.param_table.data();
      l.param_index = lane.param_set + c0;
      l.param_count = m.param_count;
      l.shared_params = g.run_shared[r] ? m.params(lane.param_set[c0]) : nullptr;
      l.overlap = lane.overlap + c0, l.overlap_rate = lane.rate + c0;
      l.normal_x = lane.nx + c0, l.normal_y = lane.ny + c0, l.normal_z = lane.nz + c0;
      l.shear_velocity_x = lane.svx + c0, l.shear_velocity_y = lane.svy + c0, l.shear_velocity_z = lane.svz + c0;
      l.radius_i = lane.ri + c0, l.radius_j = lane.rj + c0, l.mass_eff = lane.meff + c0;
      l.bonded = lane.bonded + c0;
      l.history = hl + c0, l.history_stride = int(kBlock);
      l.normal_force = lane.fn + c0;
      l.shear_force_x = lane.fsx + c0, l.shear_force_y = lane.fsy + c0, l.shear_force_z = lane.fsz + c0;
      l.status = lane.status + c0;
      m.compute_lanes(&l);
    }
  }

  // Pass 5: each contact's force stored in the pair list and added to both sides' sums where this thread
  // holds the particle's first pair (the rest are added after the loop, and walls are summed after it).
  // kSole: the only thread, which holds every particle's first pair (no test per side). kLanes: the laws' output
  // is in the lanes (else in the output structs).
  template <bool kSole, bool kLanes>
  void apply(const BlockGeometry& g) const {
    const BlockGeometry::Lanes& lane = g.lane;
    for (size_t c = 0; c < g.contacts; ++c) {
      const size_t k = g.contact[c];
      if (!g.assigned[c]) continue;
      if ((kLanes ? lane.status[c] : g.output[c].status) == 1) {
        // The bond broke: the pair continues as an ordinary, unbonded candidate.
        flags[k] = 0;
        std::fill_n(history + k * H, H, 0.0);
        fn[k] = 0;
        store(fs + 3 * k, {0, 0, 0});
        continue;
      }
      if constexpr (kLanes) history_from_lanes(g.history_lanes.data() + c, size_t(H), history + k * H);
      const int32_t i = pi[k], j = pj[k];
      const V3 n = g.normal[c];
      const double ov = g.overlap[c];
      const double normal_force = kLanes ? lane.fn[c] : g.output[c].normal_force;
      // The shear force as the law gave it, less any normal part.
      const V3 s0 = kLanes ? V3{lane.fsx[c], lane.fsy[c], lane.fsz[c]} : load(g.output[c].shear_force);
      const V3 s = s0 - dot(s0, n) * n;
      fn[k] = normal_force;
      overlap[k] = ov;
      store(fs + 3 * k, s);
      store(normal + 3 * k, n);

      add_to_sums<kSole>(i, j, normal_force, n, s, ov);
    }
  }

  // A contact's force on i (-fn n + fs; on j the opposite) and its torques about each centre, with the lever
  // arms of the relative velocity (the radius less half the overlap: energy-consistent), added to the sums of the
  // sides whose first pair this thread holds (kSole: every side).
  template <bool kSole>
  void add_to_sums(int32_t i, int32_t j, double normal_force, V3 n, V3 s, double ov) const {
    const V3 fi = pair_force_on_i(normal_force, n, s);
    if (kSole || first_owner[i] == thread) {
      add_to(F + 3 * size_t(i), fi);
      add_to(T + 3 * size_t(i), pair_torque(radius[i], ov, n, s));
    }
    if (j >= 0 && (kSole || first_owner[j] == thread)) {
      subtract_from(F + 3 * size_t(j), fi);
      add_to(T + 3 * size_t(j), pair_torque(radius[j], ov, n, s));
    }
  }

  // Pass 5 for pairs [k0, k1) that another thread has been through (it stored their forces): what apply() adds,
  // from the stored forces, in pair order. A pair that was not a contact this step (apart, a broken bond, no
  // model) is not active and adds nothing, as in apply().
  void apply_stored(size_t k0, size_t k1) const {
    for (size_t k = k0; k < k1; ++k) {
      if (flags[k] & kActive)
        add_to_sums<false>(pi[k], pj[k], fn[k], load(normal + 3 * k), load(fs + 3 * k), overlap[k]);
    }
  }
};

// What the sums after the pair loop read: the pairs' forces as the pair loop stored them, and the World's
// incidence lists.
struct ForceSums {
  const double *fn, *fs, *normal, *overlap, *radius;
  const uint8_t* flags;
  const uint16_t* model;
  const ContactModel* models;
  const uint32_t *particle_start, *particle_entries, *wall_start, *wall_entries;
  double *force, *torque;

  // Particle p's force and torque: the terms of its pairs from incidence entry `from` on added in pair order
  // to what the pair loop summed, which is where the loop's chain of additions would have gone on. Pairs
  // apart this step carry fn = 0 and fs = 0, whose terms add nothing (a sum that starts at +0 never becomes -0).
  void particle(size_t p, uint32_t from) const {
    V3 f = load(force + 3 * p), t = load(torque + 3 * p);
    const double r = radius[p];
    for (uint32_t e = from; e < particle_start[p + 1]; ++e) {
      const uint32_t entry = particle_entries[e];
      const size_t k = entry & ~kIncidenceJSide;
      const V3 n = load(normal + 3 * k), s = load(fs + 3 * k);
      const V3 fi = pair_force_on_i(fn[k], n, s);
      f = (entry & kIncidenceJSide) ? f - fi : f + fi;
      t = t + pair_torque(r, overlap[k], n, s);
    }
    store(force + 3 * p, f);
    store(torque + 3 * p, t);
  }

  // Each wall's force (the reaction of its contacts) and stiffness (the sum of their kn0), in pair order.
  void walls(Wall* w, size_t nw) const {
    for (size_t u = 0; u < nw; ++u) {
      V3 f{0, 0, 0};
      double stiffness = 0;
      for (uint32_t e = wall_start[u]; e < wall_start[u + 1]; ++e) {
        const size_t k = wall_entries[e];
        if (!(flags[k] & kActive)) continue;  // apart, or a bond broken this step
        f = f - pair_force_on_i(fn[k], load(normal + 3 * k), load(fs + 3 * k));
        stiffness += models[model[k]].kn0;
      }
      store(w[u].force.data(), f);
      w[u].stiffness = stiffness;
    }
  }
};

// In a baseline x86-64 build with GCC the functions below are compiled three times, for the baseline instruction
// set, for AVX2/FMA (x86-64-v3) and for AVX-512 (x86-64-v4), and the loader picks the best the CPU runs (an
// ifunc): the default build stays portable and still gets three-operand and fused instructions (14% fewer
// instructions, about 5% less time here than the baseline), and AVX-512's another 4% (1,500 steps of the Hooke
// box on one and on two threads, alternating with the build before, 2026-12-25; the same bits as the AVX2
// clone's). Builds that already target AVX2 (CREEPDEM_NATIVE) skip it. `flatten` inlines every pass into each
// clone: a pass left out of line (the history pass was) is compiled for the baseline only, and its vectorised
// loop then runs two lanes wide instead of four. The sums after the loop are compiled the same way, so that
// one expression gives one number in both. The same clones as a law's lanes call (plugin_helper.hpp), so that
// the kernel and the laws it calls run the same instruction set.
#define CREEPDEM_KERNEL_CLONES CREEPDEM_LANES_CLONES

// All passes over the blocks [b0, b1) of pairs; kSole: a team of one thread. A block of a thread's own range
// whose every side that thread sums (most blocks: all but those near the range's ends) adds to the sums as the
// sole thread does, without a test per side.
template <bool kSole>
inline void process_blocks(const PairKernel& kernel, size_t b0, size_t b1, size_t np, BlockGeometry& g) {
  for (size_t b = b0; b < b1; ++b) {
    const bool sole = kSole || (kernel.interior && kernel.interior[b] && kernel.thread != kNoThread);
    kernel.geometry(b * kBlock, std::min(np, (b + 1) * kBlock), g);
    kernel.separations(g);
    if (kernel.lanes) {
      kernel.prepare_lanes(g);
      kernel.laws_lanes(g);
      if (sole)
        kernel.template apply<true, true>(g);
      else
        kernel.template apply<false, true>(g);
    } else {
      kernel.prepare(g);
      kernel.laws(g);
      if (sole)
        kernel.template apply<true, false>(g);
      else
        kernel.template apply<false, false>(g);
    }
  }
}
CREEPDEM_KERNEL_CLONES
void pair_loop_alone(const PairKernel& kernel, size_t np, BlockGeometry& g) {
  process_blocks<true>(kernel, 0, (np + kBlock - 1) / kBlock, np, g);
}
CREEPDEM_KERNEL_CLONES
void pair_loop_share(const PairKernel& kernel, size_t b0, size_t b1, size_t np, BlockGeometry& g) {
  process_blocks<false>(kernel, b0, b1, np, g);
}

CREEPDEM_KERNEL_CLONES
void pair_loop_stored(const PairKernel& kernel, size_t b0, size_t b1, size_t np) {
  kernel.apply_stored(b0 * kBlock, std::min(np, b1 * kBlock));
}

CREEPDEM_KERNEL_CLONES
void continued_particles(const ForceSums& sums, const uint32_t* list, const uint32_t* from, size_t r0, size_t r1) {
  for (size_t r = r0; r < r1; ++r) sums.particle(list[r], from[r]);
}

CREEPDEM_KERNEL_CLONES
void wall_sums(const ForceSums& sums, Wall* walls, size_t nw) { sums.walls(walls, nw); }

}  // namespace

bool World::lanes_force_loop() const {
  return !models.empty() && std::all_of(models.begin(), models.end(),
                                        [](const ContactModel& m) { return m.compute_lanes != nullptr; });
}

void World::build_incidence() {
  const size_t n = particles.size(), nw = walls.size(), np = pairs.size();
  if (np >= size_t(kIncidenceJSide))
    throw Error(fmt::format("the pair list has {} pairs; the force sums index at most {}", np, kIncidenceJSide - 1));
  // A counting sort of the pairs' two sides by particle (or wall), filled in pair order.
  particle_incidence_start_.assign(n + 1, 0);
  wall_incidence_start_.assign(nw + 1, 0);
  for (size_t k = 0; k < np; ++k) {
    ++particle_incidence_start_[size_t(pairs.i[k]) + 1];
    const int32_t j = pairs.j[k];
    ++(j >= 0 ? particle_incidence_start_[size_t(j) + 1] : wall_incidence_start_[size_t(-j - 1) + 1]);
  }
  for (size_t p = 0; p < n; ++p) particle_incidence_start_[p + 1] += particle_incidence_start_[p];
  for (size_t w = 0; w < nw; ++w) wall_incidence_start_[w + 1] += wall_incidence_start_[w];
  particle_incidence_.resize(particle_incidence_start_[n]);
  wall_incidence_.resize(wall_incidence_start_[nw]);
  std::vector<uint32_t> fill(particle_incidence_start_.begin(), particle_incidence_start_.end() - 1);
  std::vector<uint32_t> wall_fill(wall_incidence_start_.begin(), wall_incidence_start_.end() - 1);
  for (size_t k = 0; k < np; ++k) {
    particle_incidence_[fill[size_t(pairs.i[k])]++] = uint32_t(k);  // i before j: the pair loop's order
    const int32_t j = pairs.j[k];
    if (j >= 0)
      particle_incidence_[fill[size_t(j)]++] = uint32_t(k) | kIncidenceJSide;
    else
      wall_incidence_[wall_fill[size_t(-j - 1)]++] = uint32_t(k);
  }
  incidence_pairs_ = np;
  incidence_valid_ = true;
  split_threads_ = 0;  // the split by threads is redone (split_sums)
}

void World::split_sums(size_t threads) {
  // In a periodic box, half the last thread's share from the front of the list (its head; any size gives the
  // same sums); none if some particle's pairs lie in the head, another range and the last thread's own range.
  const size_t nblocks = (pairs.size() + kBlock - 1) / kBlock;
  if (pair_shares_.size() != threads) pair_shares_.assign(threads, 1.0 / double(threads));
  const size_t head = box.enabled && threads > 1 ? size_t(0.5 * pair_shares_.back() * double(nblocks)) : 0;
  if (!split_sums_with_head(threads, head)) split_sums_with_head(threads, 0);
}

bool World::split_sums_with_head(size_t threads, size_t head) {
  const size_t n = particles.size(), np = pairs.size();
  const size_t nblocks = (np + kBlock - 1) / kBlock;
  loop_seconds_.assign(threads, 0.0);
  loop_blocks_.assign(threads, 0.0);
  tail_seconds_.assign(threads, 0.0);
  // Thread t's range starts where the shares before it end (whole blocks), after the head.
  head_blocks_ = std::min(head, nblocks);
  split_block_start_.assign(threads + 1, nblocks);
  split_block_start_[0] = head_blocks_;
  double before = 0;
  for (size_t t = 1; t < threads; ++t) {
    before += pair_shares_[t - 1];
    split_block_start_[t] = std::clamp(head_blocks_ + size_t(std::llround(before * double(nblocks))),
                                       split_block_start_[t - 1], nblocks);
  }
  // The list's chunks in pair order: the head (the last thread's), then each thread's range. Which chunk holds
  // pair k: the last whose start is at or before k (empty chunks skipped).
  std::vector<size_t> chunk_start(threads + 2);
  chunk_start[0] = 0;
  for (size_t t = 0; t <= threads; ++t) chunk_start[t + 1] = std::min(np, split_block_start_[t] * kBlock);
  auto chunk = [&](size_t k) {
    return size_t(std::upper_bound(chunk_start.begin(), chunk_start.end() - 1, k) - chunk_start.begin()) - 1;
  };
  auto thread_of = [&](size_t c) { return c == 0 ? threads - 1 : c - 1; };
  first_owner_.assign(n, 0);
  continued_flag_.assign(n, 0);
  std::vector<uint32_t> completer(n), continued(0), continued_from(0), continued_thread(0);
  for (size_t p = 0; p < n; ++p) {
    const uint32_t e0 = particle_incidence_start_[p], e1 = particle_incidence_start_[p + 1];
    if (e0 == e1) {  // no pairs: the thread of its index range clears (and moves) it
      first_owner_[p] = completer[p] = uint32_t(p * threads / n);
      continue;
    }
    // The entries are in pair order: the first and last pair bound the chunks the particle's pairs lie in.
    const size_t first = chunk(particle_incidence_[e0] & ~kIncidenceJSide);
    const size_t last = chunk(particle_incidence_[e1 - 1] & ~kIncidenceJSide);
    first_owner_[p] = uint32_t(thread_of(first)), completer[p] = uint32_t(thread_of(last));
    if (last == first) continue;
    if (first_owner_[p] == completer[p]) {  // the head and the last range: the last thread's alone, in order
      for (uint32_t e = e0; e < e1; ++e) {
        const size_t k = particle_incidence_[e] & ~kIncidenceJSide;
        if (k >= chunk_start[1] && k < chunk_start[threads]) return false;  // and another range between
      }
      continue;
    }
    uint32_t e = e0;
    while ((particle_incidence_[e] & ~kIncidenceJSide) < chunk_start[first + 1]) ++e;
    continued.push_back(uint32_t(p)), continued_from.push_back(e), continued_thread.push_back(completer[p]);
    continued_flag_[p] = 1;
  }
  // Grouped by thread, in their order within each group.
  counting_sort(first_owner_, threads, first_owned_start_, first_owned_);
  counting_sort(completer, threads, owned_start_, owned_);
  // Each thread's particles whose every pair lies in its range (the others' are continued; a group past the last
  // thread's holds those, unused).
  std::vector<uint32_t> enclosed_by(completer);
  for (size_t p = 0; p < n; ++p)
    if (continued_flag_[p]) enclosed_by[p] = uint32_t(threads);
  counting_sort(enclosed_by, threads + 1, enclosed_start_, enclosed_);
  // The blocks whose every side the range's own thread sums.
  interior_blocks_.assign(nblocks, 0);
  for (size_t b = 0; b < nblocks; ++b) {
    const size_t t = thread_of(chunk(b * kBlock));
    bool interior = true;
    for (size_t k = b * kBlock; k < std::min(np, (b + 1) * kBlock) && interior; ++k)
      interior = first_owner_[size_t(pairs.i[k])] == t && (pairs.j[k] < 0 || first_owner_[size_t(pairs.j[k])] == t);
    interior_blocks_[b] = interior;
  }
  std::vector<uint32_t> by_thread;
  counting_sort(continued_thread, threads, continued_start_, by_thread);
  continued_.resize(by_thread.size()), continued_from_.resize(by_thread.size());
  for (size_t r = 0; r < by_thread.size(); ++r)
    continued_[r] = continued[by_thread[r]], continued_from_[r] = continued_from[by_thread[r]];
  split_threads_ = threads;
  return true;
}

ParticleSplit World::particle_split() const {
  ParticleSplit s;
  s.count = particles.size();
  if (split_threads_ > 1 && owned_.size() == s.count && owned_start_.size() == split_threads_ + 1)
    s.start = owned_start_.data(), s.list = owned_.data(), s.threads = split_threads_;
  return s;
}

void World::set_thread_shares(std::vector<double> shares) {
  double total = 0;
  for (double s : shares) {
    if (!(s > 0) || !std::isfinite(s))
      throw Error(fmt::format("a thread's share of the pair list must be > 0, not {}", s));
    total += s;
  }
  if (shares.empty()) throw Error("set_thread_shares: no shares given");
  for (double& s : shares) s /= total;
  pair_shares_ = std::move(shares);
  window_blocks_.clear(), window_seconds_.clear(), window_tails_.clear(), steal_keep_.clear();  // a new window
  split_threads_ = 0;  // split again before the next force evaluation
}

// After a force evaluation split among the team: the threads' speeds in the pair loop (blocks per second) and
// their work after it (the sums and moves that follow each thread's range) over the last kWindow evaluations set
// their shares of the next ones, so that the threads finish together: thread t gets speed_t (T - tail_t) blocks,
// the same end T for all. A window, not one evaluation, because one evaluation's time carries interrupts and time
// slices given to other processes. The split is redone only when a share would move by more than kResplit,
// because a re-split scans every particle (split_sums). The same window sets how many blocks a thread out of work
// leaves in another's range (steal_keep_): those the other does in the time by which the taker's own work after
// the loop is the longer, so that taking blocks does not undo the shares.
void World::balance_split() {
  constexpr int kWindow = 16;        // evaluations measured before a decision
  constexpr double kResplit = 0.02;  // re-split when a share would move by more than this
  const size_t nt = split_threads_;
  const size_t nblocks = split_block_start_.back();
  if (nt < 2 || nblocks < 8 * nt) return;  // too few blocks to divide by speed
  if (window_blocks_.size() != nt)
    window_blocks_.assign(nt, 0.0), window_seconds_.assign(nt, 0.0), window_tails_.assign(nt, 0.0), window_count_ = 0;
  for (size_t t = 0; t < nt; ++t) {
    window_blocks_[t] += loop_blocks_[t];
    window_seconds_[t] += loop_seconds_[t];
    window_tails_[t] += tail_seconds_[t];
  }
  if (++window_count_ < kWindow) return;
  std::vector<double> speed(nt), tail(nt);
  double total_speed = 0, tail_blocks = 0;
  for (size_t t = 0; t < nt; ++t) {
    speed[t] = window_seconds_[t] > 0 ? window_blocks_[t] / window_seconds_[t] : 0;
    tail[t] = window_tails_[t] / window_count_;
    total_speed += speed[t];
    tail_blocks += speed[t] * tail[t];
  }
  std::fill(window_blocks_.begin(), window_blocks_.end(), 0.0);
  std::fill(window_seconds_.begin(), window_seconds_.end(), 0.0);
  std::fill(window_tails_.begin(), window_tails_.end(), 0.0);
  window_count_ = 0;
  if (!(total_speed > 0) || !std::isfinite(total_speed) || !std::isfinite(tail_blocks)) return;
  steal_keep_.assign(nt * nt, 1);
  for (size_t thief = 0; thief < nt; ++thief)
    for (size_t victim = 0; victim < nt; ++victim) {
      const double lead = (tail[thief] - tail[victim]) * speed[victim];  // blocks
      if (lead >= 1) steal_keep_[thief * nt + victim] = 1 + size_t(std::min(lead, double(nblocks)));
    }
  // The common end T of sum_t speed_t (T - tail_t) = nblocks; no thread below a tenth of an even share: each keeps
  // enough pairs for its speed to be measured.
  const double end = (double(nblocks) + tail_blocks) / total_speed;
  const double floor_share = 0.1 / double(nt);
  double largest_move = 0, sum = 0;
  std::vector<double> shares(nt);
  for (size_t t = 0; t < nt; ++t)
    sum += shares[t] = std::max(floor_share, speed[t] * (end - tail[t]) / double(nblocks));
  for (size_t t = 0; t < nt; ++t) {
    shares[t] /= sum;
    largest_move = std::max(largest_move, std::abs(shares[t] - pair_shares_[t]));
  }
  if (largest_move <= kResplit) return;
  pair_shares_ = std::move(shares);
  split_threads_ = 0;  // split again before the next force evaluation
  ++pair_resplits_;
}

void World::compute_forces() { evaluate_forces(nullptr, nullptr); }

double World::evaluate_forces(const PartPass* after, const double* known_moved2, bool same_masses) {
  auto& P = particles;
  if (needs_rebuild(known_moved2)) rebuild_pairs();
  for (auto& c : clumps) c.force.setZero(), c.torque.setZero();

  const size_t nparticles = P.size(), np = pairs.size(), nw = walls.size();
  if (!incidence_valid_ || incidence_pairs_ != np || particle_incidence_start_.size() != nparticles + 1 ||
      wall_incidence_start_.size() != nw + 1)
    build_incidence();
  // Which thread holds which particle's first pair depends on the team's size: split for the team a parallel
  // region gets here (redone when it changes, or the pair list did).
  const size_t team = size_t(std::max(1, step_threads()));
  if (team > 1 && (split_threads_ != team || first_owner_.size() != nparticles)) split_sums(team);
  const Vec3 L = box.length();
  const bool gravity = settings.gravity.squaredNorm() > 0;
  int unassigned = 0;  // first unassigned pair index + 1
  // Whether a pair without a model has been met so far (read while other threads may still be writing it).
  auto failed = [&unassigned] {
    int seen;
#pragma omp atomic read
    seen = unassigned;
    return seen != 0;
  };

  if (body_mass_.size() != nparticles) body_mass_.resize(nparticles), same_masses = false;
  const bool all_lanes = lanes_force_loop();
  const PairKernel kernel{xyz(P.pos), xyz(P.vel), xyz(P.omega), P.radius.data(), body_mass_.data(), P.phase.data(),
                          pairs.i.data(), pairs.j.data(),
                          {pairs.image[0].data(), pairs.image[1].data(), pairs.image[2].data()},
                          pairs.flags.data(), pairs.model.data(), pairs.param_set.data(), pairs.history.data(),
                          pairs.fn.data(), xyz(pairs.fs), xyz(pairs.normal), pairs.overlap.data(),
                          pairs.history_stride, xyz(P.force), xyz(P.torque), first_owner_.data(),
                          team > 1 ? interior_blocks_.data() : nullptr, 0,
                          walls.data(), models.data(), particle_assign, wall_assign,
                          box.enabled, V3{L[0], L[1], L[2]}, settings.dt, &unassigned, all_lanes};
  const ForceSums sums{pairs.fn.data(), xyz(pairs.fs), xyz(pairs.normal), pairs.overlap.data(), P.radius.data(),
                       pairs.flags.data(), pairs.model.data(), models.data(),
                       particle_incidence_start_.data(), particle_incidence_.data(),
                       wall_incidence_start_.data(), wall_incidence_.data(), xyz(P.force), xyz(P.torque)};

  bool shared_loop = false;  // the pair loop ran split among the team (so its times are worth balancing on)
  // On a split among threads: their ranges as queues and each block's "stored by another thread" flag (none on
  // one thread, which needs neither); the continued sums' pool.
  const size_t nranges = team > 1 ? split_threads_ : 0, nblocks = nranges ? (np + kBlock - 1) / kBlock : 0;
  std::unique_ptr<BlockRange[]> ranges(nranges ? new BlockRange[nranges] : nullptr);
  std::unique_ptr<std::atomic<uint8_t>[]> stored(nranges ? new std::atomic<uint8_t>[nblocks] : nullptr);
  std::unique_ptr<std::atomic<uint8_t>[]> range_done(nranges ? new std::atomic<uint8_t>[nranges] : nullptr);
  // The last range is the head [0, head) and then [split_block_start_[last], nblocks): its queue holds positions
  // 0 .. range_blocks(last), in that order (so that its sums stay in pair order), and block_at maps them.
  const size_t last = nranges ? nranges - 1 : 0, head = nranges ? head_blocks_ : 0;
  auto block_at = [&](size_t t, size_t v) {
    return t != last || v < head ? v : v - head + split_block_start_[last];
  };
  auto queue_end = [&](size_t t) { return t == last ? range_blocks(t) : split_block_start_[t + 1]; };
  for (size_t t = 0; t < nranges; ++t) ranges[t].reset(t == last ? 0 : split_block_start_[t], queue_end(t));
  for (size_t t = 0; t < nranges; ++t) range_done[t].store(0, std::memory_order_relaxed);
  std::atomic<uint8_t> head_done{0};  // every pair of the head is in its sums (the last thread's range)
  for (size_t b = 0; b < nblocks; ++b) stored[b].store(0, std::memory_order_relaxed);
  // Blocks a thread leaves in another's range instead of taking them (1: none), so that the thread whose work
  // after the loop is longer stops taking blocks earlier (balance_split).
  auto keep_for = [&](size_t thief, size_t victim) {
    return steal_keep_.size() == nranges * nranges ? steal_keep_[thief * nranges + victim] : size_t(1);
  };
  const ParticleSplit split = particle_split();
  std::atomic<uint64_t> blocks_taken_over{0};
  std::vector<double> moved2(team, 0.0);  // each thread's result of `after`
  // A particle's weight is added once its sum is complete (the order of one thread's run).
  auto add_weight = [&](size_t p) { P.force[p] += P.mass[p] * settings.gravity; };
#pragma omp parallel num_threads(int(team))
  {
    const size_t t = size_t(omp_get_thread_num()), nt = size_t(omp_get_num_threads());
    PairKernel mine = kernel;  // with this thread's number
    mine.thread = uint32_t(t);
    BlockGeometry g;
    if (kernel.lanes) g.history_lanes.assign(kBlock * size_t(pairs.history_stride), 0.0);
    // The masses the contacts see, once per evaluation (clumps form and spheres grow between evaluations),
    // instead of a clump lookup for each side of every contact; each by the thread that moves the particle. Not
    // within one advance(), where they stay as they are: neither the pass nor its barrier (the threads' pair
    // loops read what the last evaluation's passes wrote, and the region's start orders that).
    if (!same_masses) {
      const ParticleSplit::Part moved = split.part(t, nt);
      for (size_t e = moved.begin; e < moved.end; ++e)
        body_mass_[moved.particle(e)] = contact_mass(moved.particle(e));
#pragma omp barrier
    }
    // A team of another size than the split's (a region nested in another, or limited) takes the one-thread
    // path on its first thread (the decision is the same for the whole team).
    if (nt == 1 || nt != split_threads_) {
      if (t == 0) {
        std::fill_n(P.force.data(), nparticles, Vec3::Zero());
        std::fill_n(P.torque.data(), nparticles, Vec3::Zero());
        pair_loop_alone(mine, np, g);
        if (gravity)
          for (size_t p = 0; p < nparticles; ++p) add_weight(p);
        if (after && !failed()) moved2[0] = (*after)(split.part(0, 1));
      }
    } else {
      // Each thread clears the sums it starts (no other thread adds to them: the continued sums wait for the
      // ranges that start them) and runs its range from the front. Out of work, it takes blocks from the back of
      // the others' ranges, storing their pairs' forces only; then it adds, in pair order, what the others stored
      // from the back of its own range.
      // So a thread slowed down for a while (another process on its core) leaves its work to the others, and
      // every sum is still the chain of its pairs in pair order.
      const double started = omp_get_wtime();
      const uint32_t* const starts = first_owned_.data() + first_owned_start_[t];
      const size_t nstarts = first_owned_start_[t + 1] - first_owned_start_[t];
      for (size_t e = 0; e < nstarts; ++e) P.force[starts[e]].setZero(), P.torque[starts[e]].setZero();
      // The head's pairs are all in the sums once the last thread is past it (the continued sums of the border
      // after it wait for that).
      bool head_set = false;
      auto past = [&](size_t v) {
        if (t == last && !head_set && v >= head) head_done.store(1, std::memory_order_release), head_set = true;
      };
      size_t first, taken, blocks = 0;
      for (; ranges[t].take(false, kOwnChunk, first, taken); blocks += taken) {
        const size_t end = first + taken, split_at = t == last ? std::clamp(head, first, end) : end;
        if (split_at > first) pair_loop_share(mine, first, split_at, np, g);
        if (end > split_at) pair_loop_share(mine, block_at(t, split_at), block_at(t, end - 1) + 1, np, g);
        past(end);
      }
      PairKernel stores_only = kernel;  // another range's pairs are in no sum of this thread's
      stores_only.thread = kNoThread;
      size_t taken_over = 0;
      for (size_t d = 1; d < nt && share_blocks; ++d) {
        const size_t u = (t + d) % nt;
        for (const size_t keep = keep_for(t, u); ranges[u].take(true, 1, first, taken, keep); ++taken_over) {
          const size_t b = block_at(u, first);
          pair_loop_share(stores_only, b, b + 1, np, g);
          stored[b].store(1, std::memory_order_release);
        }
      }
      const double looped = omp_get_wtime();
      loop_seconds_[t] = looped - started;
      loop_blocks_[t] = double(blocks + taken_over);
      if (taken_over) blocks_taken_over.fetch_add(taken_over, std::memory_order_relaxed);
      double waited = 0;  // in the rest, for other threads
      // Until `flag` is set: another thread is on it (microseconds), unless it lost its core: then this one
      // yields after a while.
      auto wait_for = [&](const std::atomic<uint8_t>& flag) {
        if (flag.load(std::memory_order_acquire)) return;
        const double since = omp_get_wtime();
        for (int spins = 0; !flag.load(std::memory_order_acquire); ++spins)
          if (spins < 1000) pause();
          else std::this_thread::yield();
        waited += omp_get_wtime() - since;
      };
      for (size_t v = ranges[t].taken_from(), end = queue_end(t); v < end; ++v) {
        const size_t b = block_at(t, v);
        wait_for(stored[b]);
        pair_loop_stored(mine, b, b + 1, np);
        past(v + 1);
      }
      past(head);  // (the range is through: so is its head, whichever of the loops above passed it)
      // Every pair of this range is through: no thread reads the particles whose pairs all lie in it any more,
      // and their sums are complete.
      range_done[t].store(1, std::memory_order_release);
      if (t == 0) shared_loop = true;
      if (gravity)
        for (size_t e = 0; e < nstarts; ++e)
          if (!continued_flag_[starts[e]]) add_weight(starts[e]);
      // Those particles move now (not after an error, reported below), while other threads may still be in
      // their ranges: no barrier, so that the work after each thread's loop overlaps the others' loops.
      if (after && !failed()) moved2[t] = (*after)({enclosed_.data(), enclosed_start_[t], enclosed_start_[t + 1]});
      // The continued sums: each thread those whose last pairs its range holds (their terms are in its caches;
      // the same thread moves them next), once the earlier ranges that hold their other pairs are through.
      // Each particle's chain is its own. (Handed out in chunks to whichever thread was free, or taken from the
      // back of a late thread's part, their terms were loaded from the other core: two threads ran 2% slower than
      // with each thread on its own part; and with the continued sums of both interfaces of a periodic box split
      // between two threads, 2% slower than with the later thread doing all.)
      const size_t r0 = continued_start_[t], r1 = continued_start_[t + 1];
      if (r1 > r0) {
        if (t != last && head) wait_for(head_done);
        for (size_t u = 0; u < t; ++u) wait_for(range_done[u]);
      }
      continued_particles(sums, continued_.data(), continued_from_.data(), r0, r1);
      if (gravity)
        for (size_t r = r0; r < r1; ++r) add_weight(continued_[r]);
      // Every range that reads them is through: they move too.
      if (after && !failed())
        moved2[t] = std::max(moved2[t], (*after)({continued_.data(), r0, r1}));
      tail_seconds_[t] = omp_get_wtime() - looped - waited;
    }
  }
  if (unassigned) {
    const size_t k = size_t(unassigned - 1);
    const int32_t i = pairs.i[k], j = pairs.j[k];
    throw Error(j < 0 ? fmt::format("no contact model assigned for {} particles against walls (particle {}, wall '{}')",
                                    phase_name(P.phase[i]), i, walls[-j - 1].name)
                      : fmt::format("no contact model assigned for {}-{} contacts (particles {} and {})",
                                    phase_name(P.phase[i]), phase_name(P.phase[j]), i, j));
  }
  wall_sums(sums, walls.data(), nw);  // few contacts: serial
  accumulate_clump_forces();
  blocks_taken_over_ += blocks_taken_over.load();
  if (shared_loop && balance_threads) balance_split();
  return *std::max_element(moved2.begin(), moved2.end());
}

}  // namespace creepdem
