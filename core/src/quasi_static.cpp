#include <creepdem/errors.hpp>
#include <creepdem/quasi_static.hpp>
#include <fmt/format.h>

#include "amg_preconditioner.hpp"
#include "first_guess.hpp"
#include "stiffness_assembly.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCholesky>
#ifdef CREEPDEM_WITH_CHOLMOD
#include <Eigen/CholmodSupport>
#endif
#include <Eigen/Sparse>
#include <dlfcn.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace creepdem {

namespace {
// What one contact contributes over a step: F_i = f0 + Kc * (d_j - d_i) at the contact point.
struct Linearised {
  Vec3 f0;
  Mat3 kc;
  double an, bn;  // normal force at no motion, and its slope in the overlap increment
};
// A stiffness that is not positive definite: softening contacts (damage) over the step, which a shorter step
// may not have (step_within halves it), or a specimen that fails.
class NotPositiveDefinite : public Error {
 public:
  using Error::Error;
};
}  // namespace

#ifdef CREEPDEM_WITH_CHOLMOD
struct QuasiStaticSolver::Factor : Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> {
  // Bytes of the factor its symbolic analysis laid out (values and row indices of the supernodes); infinite
  // when the analysis failed (CHOLMOD says "problem too large" when the fill passes its integer range).
  double predicted_bytes() {
    const cholmod_factor* L = m_cholmodFactor;
    if (!L) return INFINITY;
    const double index_bytes = L->itype == CHOLMOD_LONG ? sizeof(SuiteSparse_long) : sizeof(int);
    return L->is_super ? double(L->xsize) * sizeof(double) + double(L->ssize) * index_bytes
                       : double(cholmod().lnz) * (sizeof(double) + index_bytes);
  }
  // Flops of one factorisation over flops of one solve with it (forward and back: 4 per entry of L), as the
  // symbolic analysis counts them: how many preconditioned iterations a factorisation is worth.
  double factor_over_solve() {
    const double lnz = cholmod().lnz;
    return lnz > 0 ? cholmod().fl / (4 * lnz) : 0;
  }
};
#else
struct QuasiStaticSolver::Factor : Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> {
  double predicted_bytes() { return 0; }  // not predicted: direct_max_dofs alone decides
  double factor_over_solve() { return 0; }
};
#endif

namespace {
double physical_memory_bytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 8e9;
}
double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace
void QuasiStaticSolver::FactorDeleter::operator()(Factor* f) const { delete f; }

namespace {
// Threads of the BLAS under CHOLMOD (OpenBLAS, when it is the one loaded: its own call, looked up at run time so
// that any other BLAS works too). A small factor's supernodes are too small to share: its BLAS threads only
// spin while ours work, which on the default creep_validation specimen (a 16 MB factor, two threads) made the
// loading stage 24.2 s instead of 18.9 s (medians of three runs). A large factor's dense blocks do gain from them.
bool small_factor(double factor_bytes) { return factor_bytes < 256e6; }
void set_blas_threads_for(double factor_bytes) {
  using SetThreads = void (*)(int);
  static const auto set = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  static int current = -1;
  const int wanted = small_factor(factor_bytes) ? 1 : omp_get_max_threads();
  if (set && wanted != current) set(wanted), current = wanted;
}

// CHOLMOD's own OpenMP loops (in its supernodal factorisation) ask for CHOLMOD_OMP_NUM_THREADS threads, a
// number fixed when it was built (4 in Debian's), whatever omp_set_num_threads says. On a small factor those
// teams of 4 on 2 cores spend their time waking and parking threads: on the default creep_validation specimen
// (one thread) the loading stage took 14.7 s against 10.8 s with CHOLMOD kept to one thread (OMP_THREAD_LIMIT=1),
// a fifth of the samples in futex calls. While one of these is alive, parallel regions run on the calling thread
// only (no active level allowed); our own code holds none inside it.
class SerialCholmod {
 public:
  explicit SerialCholmod(bool serial) : serial_(serial), saved_(omp_get_max_active_levels()) {
    if (serial_) omp_set_max_active_levels(0);
  }
  ~SerialCholmod() {
    if (serial_) omp_set_max_active_levels(saved_);
  }
  SerialCholmod(const SerialCholmod&) = delete;
  SerialCholmod& operator=(const SerialCholmod&) = delete;

 private:
  bool serial_;
  int saved_;
};
}  // namespace

namespace {
// Vectors from this length on are updated on all the threads (shorter ones: the team's start costs more).
constexpr Eigen::Index kParallelVectorSize = 100000;

// Preconditioned conjugate gradients on K q = f from the q given, until the residual is below tolerance x |f| or
// after max_iterations; precondition(r, z) sets z = M^-1 r. Returns the iterations taken and adds them to stats,
// whose cg_error becomes the final relative residual (and *start_residual, when given, |f - K q| at the start).
// Both solvers use it: the kept factor's and the multigrid's.
template <class Matrix, class Precondition>
int conjugate_gradients(const Matrix& K, const Eigen::VectorXd& f, Eigen::VectorXd& q, const Precondition& precondition,
                        double tolerance, int max_iterations, QuasiStaticStats& stats,
                        double* start_residual = nullptr) {
  const double fnorm = f.norm();
  Eigen::VectorXd r = f - K * q, z, Ap;
  if (start_residual) *start_residual = r.norm();
  precondition(r, z);
  Eigen::VectorXd p = z;
  double rz = r.dot(z);
  int it = 0;
  for (; it < max_iterations && r.norm() > tolerance * fnorm; ++it) {
    Ap.noalias() = K * p;
    const double alpha = rz / p.dot(Ap);
    // The updates element by element on all the threads (each element's own arithmetic: Eigen's numbers); the
    // dot products and norms stay Eigen's, whose order of additions is its own.
    const Eigen::Index n = q.size();
#pragma omp parallel for schedule(static) if (n >= kParallelVectorSize)
    for (Eigen::Index i = 0; i < n; ++i) q[i] += alpha * p[i], r[i] -= alpha * Ap[i];
    precondition(r, z);
    const double rz_next = r.dot(z), beta = rz_next / rz;
#pragma omp parallel for schedule(static) if (n >= kParallelVectorSize)
    for (Eigen::Index i = 0; i < n; ++i) p[i] = z[i] + beta * p[i];
    rz = rz_next;
  }
  stats.cg_iterations += it;
  stats.cg_error = r.norm() / fnorm;
  return it;
}
}  // namespace

QuasiStaticSolver::QuasiStaticSolver(World& world, QuasiStaticOptions options) : w_(world), opt_(options) {}
QuasiStaticSolver::~QuasiStaticSolver() = default;

bool multigrid_available() { return AmgPreconditioner::available(); }

// Conjugate gradients preconditioned by one multigrid V-cycle per iteration (large specimens: see
// QuasiStaticOptions::multigrid_min_dofs). Main solves and corrections have a hierarchy each: their matrices
// differ by the viscous elements' share of every contact, and one hierarchy for both was a poor preconditioner
// for each (the first full-fidelity step took 816 iterations with one, most of them in corrections). Before a
// solve its hierarchy is refreshed from the solve's K (multigrid_refresh_main, multigrid_refresh_corrections;
// with our own cycle only), else set up anew (multigrid_setup_every_main_solve) or kept as it is. A hierarchy is a
// preconditioner only, so one not set up from this K serves as long as it does its job, judged by the rate at
// which the first solve after its set-up reduced the residual: a solve that has not converged after
// multigrid_resetup_ratio times the iterations that rate predicts (plus 10) sets it up anew from its K and goes
// on from its current iterate.
void QuasiStaticSolver::solve_multigrid(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& f,
                                        bool correction, Eigen::VectorXd& q, QuasiStaticStats& stats) {
  stats.direct = false;
  stats.multigrid = true;
  Multigrid& mg = multigrid_[correction ? 1 : 0];
  const double fnorm = f.norm();
  const double tolerance = correction ? opt_.multigrid_correction_tolerance : opt_.multigrid_tolerance;
  const auto setup = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    if (!mg.cycle) mg.cycle = std::make_unique<AmgPreconditioner>();
    mg.cycle->setup(K, walls_, opt_.multigrid_chebyshev ? AmgSmoother::chebyshev : AmgSmoother::l1_gauss_seidel);
    ++stats.multigrid_setups;
    stats.multigrid_seconds += seconds_since(t0);
    mg.rate = 0;
  };
  const auto refresh = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    const bool done = mg.cycle->refresh(K);
    stats.multigrid_refreshes += done;
    stats.multigrid_seconds += seconds_since(t0);
    return done;
  };
  bool fresh = false;
  const bool own_hierarchy = !correction && opt_.multigrid_setup_every_main_solve;
  const bool refreshing = correction ? opt_.multigrid_refresh_corrections : opt_.multigrid_refresh_main;
  if (!mg.cycle || !mg.cycle->ready() || mg.cycle->rows() != K.rows()) setup(), fresh = true;
  else if (!(refreshing && refresh()) && own_hierarchy) setup(), fresh = true;
  // K is symmetric: its arrays read as rows are the same matrix, and Eigen spreads a row-major product over
  // the threads (as our V-cycle spreads its own products: chebyshev_vcycle.hpp).
  const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor>> K_rows(
      K.rows(), K.cols(), K.nonZeros(), K.outerIndexPtr(), K.innerIndexPtr(), K.valuePtr());
  // First guess: a main solve starts from the multiple of the last main solve's answer nearest this one's in K's
  // energy norm (creep increments change slowly from step to step: first_guess.hpp); a correction, a Newton
  // iteration on a small residual, from zero.
  Eigen::VectorXd guess = Eigen::VectorXd::Zero(K.rows());
  double start_residual = fnorm;
  if (!correction && main_solution_.size() == K.rows()) {
    FirstGuess g = energy_scaled_guess(main_solution_, K_rows * main_solution_, f);
    guess = std::move(g.q), start_residual = g.residual_norm;
  }
  const auto cycle = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { mg.cycle->apply(r, z); };
  double reached_from = fnorm;  // the residual the last pcg started from
  const auto pcg = [&](const Eigen::VectorXd& start, int max_iterations) {
    q = start;
    const int it = conjugate_gradients(K_rows, f, q, cycle, tolerance, max_iterations, stats, &reached_from);
    return std::make_pair(q.allFinite() && stats.cg_error <= tolerance, it);
  };
  // A hierarchy not set up from this K gets the iterations it is expected to need; past them it is set up from
  // this K and the iterations go on from where they are (a set-up costs about as much as 25 iterations on two
  // threads at full fidelity, a refresh about 12).
  const double needed = mg.rate < 0 ? std::log(tolerance * fnorm / start_residual) / mg.rate : 0.0;
  const int expected = int(opt_.multigrid_resetup_ratio * std::max(needed, 0.0)) + 10;
  auto [converged, iterations] = pcg(guess, fresh ? opt_.multigrid_max_iterations : expected);
  if (!converged && !fresh) {
    setup(), fresh = true;
    const Eigen::VectorXd reached = q.allFinite() ? q : guess;
    std::tie(converged, iterations) = pcg(reached, opt_.multigrid_max_iterations);
  }
  if (!converged)
    throw Error(fmt::format("quasi-static step at t = {:.6g} s: the equilibrium solve failed ({} multigrid-"
                            "preconditioned iterations, relative residual {:.3g}); is part of the specimen "
                            "unsupported?",
                            w_.time, iterations, stats.cg_error));
  // The rate of a fresh hierarchy: log of the residual's reduction per iteration (kept when the solve took none).
  const double reduction = stats.cg_error * fnorm / reached_from;
  if (fresh && iterations > 0 && reduction > 0 && reduction < 1) mg.rate = std::log(reduction) / iterations;
  if (!correction) main_solution_ = q;
}

// K q = f. A sparse Cholesky factorisation when it fits: the packing's rattlers and loosely held clumps give K eigenvalues
// down at the regularisation (1e-10 of the contacts'), where plain conjugate gradients stall (seen: residual
// 0.44 after 20000 iterations on the quick creep_validation specimen) while a factorisation does not care.
// K hardly changes from step to step (the Burger's elements' effective stiffness over dt is fixed for a fixed
// dt; only the geometry and the contact set drift), so the factor of an earlier K is kept and used as the
// preconditioner of conjugate gradients on the current one: a few iterations instead of a factorisation
// (11,215 unknowns on the quick specimen: 0.06 s with CHOLMOD and OpenBLAS, 0.36 s with the reference BLAS).
// When they do not converge within refactor_iterations (or more, see patience below), K is factorised anew.
// Large specimens go to solve_multigrid instead.
void QuasiStaticSolver::solve(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& f, double dt, int pass,
                              bool correction, Eigen::VectorXd& q, QuasiStaticStats& stats) {
  const auto fail = [&](const std::string& how) {
    throw Error(fmt::format("quasi-static step at t = {:.6g} s: the equilibrium solve failed ({}); is part of the "
                            "specimen unsupported?",
                            w_.time, how));
  };
  const double fnorm = f.norm();
  if (fnorm == 0) {
    q = Eigen::VectorXd::Zero(K.rows());
    stats.cg_error = 0;
    return;
  }
  if (AmgPreconditioner::available() && K.rows() >= opt_.multigrid_min_dofs) {
    solve_multigrid(K, f, correction, q, stats);
    return;
  }
  if (!direct_refused_ && K.rows() <= opt_.direct_max_dofs) {
    stats.direct = true;
    // Preconditioned conjugate gradients with the kept factor. A body that had no contact (or only the one
    // that has since opened) when the factor was made is held there by the 1e-10 regularisation alone, so
    // the factor's answer for it is off by up to 1e10 once a contact holds it (seen: a first residual 7e9
    // times the load, which 300 iterations could not remove). Such bodies are taken out of the factor's part
    // and preconditioned by their own block of K (an additive preconditioner, still symmetric).
    std::vector<Eigen::Index> changed;  // first DOF of each body whose stiffness jumped since the factorisation
    std::vector<Eigen::LDLT<Eigen::MatrixXd>> changed_blocks;
    const auto group_size = [&](Eigen::Index d) -> Eigen::Index { return d < K.rows() - walls_ ? 6 : 1; };
    const auto mark_changed = [&] {
      changed.clear(), changed_blocks.clear();
      const Eigen::VectorXd kd = K.diagonal();
      for (Eigen::Index d = 0; d < K.rows(); d += group_size(d)) {
        bool moved = false;
        for (Eigen::Index e = d; e < d + group_size(d); ++e) {
          const double ratio = kd[e] / factor_diag_[e];
          moved |= !(ratio < opt_.changed_ratio && ratio > 1 / opt_.changed_ratio);
        }
        if (moved) {
          changed.push_back(d);
          changed_blocks.emplace_back(Eigen::MatrixXd(K.block(d, d, group_size(d), group_size(d))));
        }
      }
    };
    const auto precondition = [&](const Eigen::VectorXd& r) {
      const SerialCholmod serial(small_factor(factor_->predicted_bytes()));
      if (changed.empty()) return Eigen::VectorXd(factor_->solve(r));
      Eigen::VectorXd rm = r;
      for (Eigen::Index d : changed) rm.segment(d, group_size(d)).setZero();
      Eigen::VectorXd z = factor_->solve(rm);
      for (size_t c = 0; c < changed.size(); ++c) {
        const Eigen::Index d = changed[c], g = group_size(d);
        z.segment(d, g) = changed_blocks[c].solve(r.segment(d, g));
      }
      return z;
    };
    const auto pcg = [&](int max_it) {
      mark_changed();
      q = precondition(f);
      const auto into = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = precondition(r); };
      conjugate_gradients(K, f, q, into, opt_.cg_tolerance, max_it, stats);
      return q.allFinite() && stats.cg_error <= opt_.cg_tolerance;
    };
    // How many iterations to give the kept factor before factorising anew: refactor_iterations, or more when a
    // factorisation costs far more than a solve (large 3D specimens), up to refactor_iterations_max. Counted
    // in flops, not seconds, so that a rerun makes the same choices.
    const int patience =
        std::clamp(int(std::lround(opt_.refactor_effort * factor_over_solve_)), opt_.refactor_iterations,
                   std::max(opt_.refactor_iterations, opt_.refactor_iterations_max));
    // The kept factor is of a first pass (all contacts). A later pass differs from it by the contacts just
    // released, which takes conjugate gradients more iterations but still far less than a factorisation.
    if (factor_ && factor_rows_ == K.rows() && pcg(pass == 0 ? patience : 3 * patience)) return;
    // An equilibrium correction (the instantaneous, elastic K) is a Newton iteration: an inexact solve with the
    // step's factor does its job, and factorising its K would throw away the factor the next steps need.
    if (correction && factor_ && factor_rows_ == K.rows() && stats.cg_error <= opt_.correction_tolerance) return;
    // Same sparsity pattern as the kept factor: only the numeric factorisation is redone.
    const bool same_pattern =
        factor_ && factor_rows_ == K.rows() && pattern_outer_.size() == size_t(K.outerSize() + 1) &&
        pattern_inner_.size() == size_t(K.nonZeros()) &&
        std::equal(pattern_outer_.begin(), pattern_outer_.end(), K.outerIndexPtr()) &&
        std::equal(pattern_inner_.begin(), pattern_inner_.end(), K.innerIndexPtr());
    const auto t0 = std::chrono::steady_clock::now();
    if (!same_pattern) {
      factor_.reset(new Factor());
#ifdef CREEPDEM_WITH_CHOLMOD
      // One fill-reducing ordering, chosen by size, never CHOLMOD's default search (which may try its own
      // nested dissection, with random numbers from a stream of its own): a run resumed from a checkpoint
      // must order (and round) exactly as the uninterrupted run did. AMD on small systems; on large ones
      // METIS nested dissection, since AMD's fill grows much faster on a 3D network: the full-fidelity
      // specimen (723,643 unknowns) overflowed CHOLMOD's integer range with AMD; with METIS its factor takes
      // 9.4 GB. METIS runs with its default (fixed) seed, but bit-identical resume at that size is not tested:
      // test_resume's specimen is far below metis_min_dofs.
      factor_->cholmod().print = 0;  // its "not positive definite" warning: the error below says it, with why
      factor_->cholmod().nmethods = 1;
      factor_->cholmod().method[0].ordering = K.rows() >= opt_.metis_min_dofs ? CHOLMOD_METIS : CHOLMOD_AMD;
#endif
      factor_->analyzePattern(K);
      // A factor too large for the memory is refused before it is allocated; the step goes on by conjugate
      // gradients (and so do the later ones: K's fill does not shrink as the specimen creeps).
      const double budget = opt_.direct_max_bytes > 0 ? opt_.direct_max_bytes : 0.5 * physical_memory_bytes();
      const double bytes = factor_->predicted_bytes();
      if (bytes > budget) {
        factor_.reset();
        direct_refused_ = true;
        stats.direct = false;
        stats.factor_bytes = bytes;
        solve(K, f, dt, pass, correction, q, stats);
        return;
      }
      set_blas_threads_for(bytes);
      pattern_outer_.assign(K.outerIndexPtr(), K.outerIndexPtr() + K.outerSize() + 1);
      pattern_inner_.assign(K.innerIndexPtr(), K.innerIndexPtr() + K.nonZeros());
    }
    {
      const SerialCholmod serial(small_factor(factor_->predicted_bytes()));
      factor_->factorize(K);
    }
    factor_rows_ = K.rows();
    factor_diag_ = K.diagonal();
    factor_over_solve_ = factor_->factor_over_solve();
    ++stats.factorisations;
    stats.factor_bytes = factor_->predicted_bytes();
    stats.factor_over_solve = factor_over_solve_;
    stats.factor_seconds += seconds_since(t0);
    if (factor_->info() != Eigen::Success) {
      factor_.reset();
      throw NotPositiveDefinite(fmt::format(
          "quasi-static step at t = {:.6g} s: the equilibrium solve failed (the sparse factorisation failed: the "
          "stiffness is not positive definite, i.e. contacts are softening (damage near rupture: a specimen "
          "failing) or part of the specimen is unsupported, also over steps of 1/{} of this one)",
          w_.time, 1 << opt_.max_halvings));
    }
    if (!pcg(10)) fail(fmt::format("direct solve, relative residual {:.3g}", stats.cg_error));
    return;
  }
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper> cg;
  cg.setTolerance(opt_.cg_tolerance);
  cg.setMaxIterations(opt_.cg_max_iterations);
  cg.compute(K);
  if (last_solution_.size() == K.rows()) q = cg.solveWithGuess(f, last_solution_ * (dt / last_dt_));
  else q = cg.solve(f);
  stats.cg_iterations += int(cg.iterations());
  stats.cg_error = cg.error();
  if (cg.info() != Eigen::Success && cg.error() > 1e3 * opt_.cg_tolerance)
    fail(fmt::format("{} conjugate-gradient iterations, relative residual {:.3g}", cg.iterations(), cg.error()));
}

// A step is linearised at its start; what the linearisation misses shows after the commit as out-of-balance
// forces: large rotations of loosely held clumps (a clump turned by theta moves its far members by r theta^2/2
// beyond the linear prediction, against aggregate contacts of 3e8 N/m), contacts that slip, and soft bodies
// whose step was capped. Left alone, they accumulate (seen: the platen stress 17% above its target after
// 600 s on the quick specimen). Each correction is a Newton iteration at the end of the step: the same solve
// from the committed state over a step of 1e-6 dt, i.e. the instantaneous (elastic) response of every
// contact, which moves no viscous element measurably and does not advance time.
// When the corrections do not bring the out-of-balance force below reject_tolerance (an avalanche of contacts
// opening and closing within one long step), the step is undone and taken as two halves, down to
// 2^-max_halvings of it; a half that leaves the wall about as far off as the whole step did
// (futile_halving_ratio) is kept, since a shorter step does not help there.
QuasiStaticStats QuasiStaticSolver::step(double dt, const std::vector<WallLoad>& loads) {
  if (!(dt > 0)) throw Error(fmt::format("quasi-static step: dt = {} must be > 0", dt));
  double load = 0;
  for (const auto& l : loads) load += std::abs(l.stress * l.area);
  return step_within(dt, loads, load, 0, std::numeric_limits<double>::infinity());
}

namespace {
void accumulate(QuasiStaticStats& into, const QuasiStaticStats& more) {
  into.cg_iterations += more.cg_iterations;
  into.factorisations += more.factorisations;
  into.released += more.released;
  into.closed += more.closed;
  into.capped += more.capped;
  into.corrections += more.corrections;
  into.halvings += more.halvings;
  into.factor_seconds += more.factor_seconds;
  into.multigrid_setups += more.multigrid_setups;
  into.multigrid_refreshes += more.multigrid_refreshes;
  into.multigrid_seconds += more.multigrid_seconds;
  if (more.factor_bytes > 0) into.factor_bytes = more.factor_bytes, into.factor_over_solve = more.factor_over_solve;
  into.cg_error = std::max(into.cg_error, more.cg_error);
  into.residual_after = more.residual_after;
  into.load_error = more.load_error;
  into.dofs = more.dofs, into.contacts = more.contacts, into.direct = more.direct;
  into.multigrid = more.multigrid;
  into.active_set_passes = std::max(into.active_set_passes, more.active_set_passes);
}
}  // namespace

QuasiStaticStats QuasiStaticSolver::step_within(double dt, const std::vector<WallLoad>& loads, double load,
                                                int depth, double whole_step_error) {
  const bool may_halve = load > 0 && depth < opt_.max_halvings;
  // The state to go back to if the step is halved: one kept copy per depth, assigned over (its arrays keep their
  // memory, so a step costs no fresh allocation of a whole specimen).
  if (may_halve && snapshots_.size() <= size_t(depth)) snapshots_.resize(size_t(depth) + 1);
  World* before = nullptr;
  if (may_halve) {
    if (!snapshots_[size_t(depth)]) snapshots_[size_t(depth)] = std::make_unique<World>(w_);
    else *snapshots_[size_t(depth)] = w_;
    before = snapshots_[size_t(depth)].get();
  }
  QuasiStaticStats stats;
  bool softened = false;
  try {
    stats = advance(dt, loads, true, load);
    for (int c = 0; c < opt_.max_corrections && load > 0 && stats.load_error > opt_.residual_tolerance * load; ++c) {
      QuasiStaticStats more = advance(1e-6 * dt, loads, false, load);
      more.corrections = 1;
      accumulate(stats, more);
    }
  } catch (const NotPositiveDefinite&) {
    // Damaging contacts lose more force over a long step than their stiffness gains: a shorter step may be
    // fine (seen: burgers_damage at 5e-5 1/s on the quick specimen, K indefinite at a 60 s step at t = 450 s,
    // creeping on for 3 h at shorter ones). After max_halvings the specimen is failing: the error stands.
    if (!may_halve) throw;
    softened = true;
  }
  const bool futile =
      opt_.futile_halving_ratio > 0 && stats.load_error >= opt_.futile_halving_ratio * whole_step_error;
  if (!softened && (!may_halve || stats.load_error <= opt_.reject_tolerance * load || futile)) return stats;
  w_ = *before;
  QuasiStaticStats halves;
  halves.halvings = 1;
  const double error = softened ? std::numeric_limits<double>::infinity() : stats.load_error;
  accumulate(halves, step_within(0.5 * dt, loads, load, depth + 1, error));
  accumulate(halves, step_within(0.5 * dt, loads, load, depth + 1, error));
  return halves;
}

QuasiStaticStats QuasiStaticSolver::advance(double dt, const std::vector<WallLoad>& loads, bool advance_time,
                                            double load) {
  World& w = w_;
  auto& P = w.particles;
  auto& C = w.pairs;
  w.settings.dt = dt;
  // Current geometry of every contact (normal, overlap), and new contacts activated, by a force pass of
  // zero length: it moves no history forward (a pass of length dt here would relax every contact at rest
  // once more per step).
  w.settings.dt = 0;
  w.compute_forces();
  w.settings.dt = dt;

  // Bodies: every free sphere and every clump has 6 DOF; fixed spheres none; each loaded wall one.
  std::vector<int> body_of(P.size(), -1);
  int nb = 0;
  for (size_t p = 0; p < P.size(); ++p)
    if (P.clump[p] < 0 && !P.fixed[p]) body_of[p] = nb++;
  const int first_clump = nb;
  for (size_t p = 0; p < P.size(); ++p)
    if (P.clump[p] >= 0) body_of[p] = first_clump + P.clump[p];
  nb += int(w.clumps.size());
  std::vector<int> wall_dof(w.walls.size(), -1);
  for (size_t l = 0; l < loads.size(); ++l) {
    if (loads[l].wall < 0 || size_t(loads[l].wall) >= w.walls.size())
      throw Error(fmt::format("quasi-static step: no wall {}", loads[l].wall));
    wall_dof[loads[l].wall] = 6 * nb + int(l);
  }
  const int ndof = 6 * nb + int(loads.size());
  auto body_centre = [&](int32_t p) -> Vec3 { return P.clump[p] >= 0 ? w.clumps[P.clump[p]].pos : P.pos[p]; };

  // Linearise every active contact by probing its contact law on a copy of its history.
  const size_t np = C.size();
  std::vector<Linearised> lin(np);
  std::vector<uint8_t> use(np, 0), lin_valid(np, 0), potential(np, 0), flips(np, 0);
  // Geometry of every linearised pair: the contacts' from the force pass, the near pairs' computed below.
  std::vector<Vec3> normal(C.normal.begin(), C.normal.end());
  std::vector<double> overlap(C.overlap.begin(), C.overlap.end());
  const int H = C.history_stride;
  const Vec3 L = w.box.length();
  // What a contact law is told of pair (i, j) (j < 0: a wall) at this overlap and normal.
  const auto law_input = [&](int32_t i, int32_t j, const Vec3& n, double overlap_now, double step) {
    creepdem_contact_input in{};
    in.dt = step;
    in.overlap = overlap_now;
    for (int d = 0; d < 3; ++d) in.normal[d] = n[d];
    in.radius_i = P.radius[i];
    in.radius_j = j >= 0 ? P.radius[j] : 0.0;
    const double mi = w.contact_mass(size_t(i));
    const double mj = j >= 0 ? w.contact_mass(size_t(j)) : 0.0;
    in.mass_eff = j >= 0 ? mi * mj / (mi + mj) : mi;
    in.phase_pair = j >= 0 ? P.phase[i] * kPhaseCount + P.phase[j] : 100 + P.phase[i];
    return in;
  };
  // Each pair's linearisation is its own (its entries of lin, use, lin_valid, and a scratch history per thread),
  // so the threads share the pairs: the same numbers at any thread count. (These loops, the active-set passes'
  // below and the contact laws' probes were the step's own serial code: ~12 s of a full-fidelity loading of
  // ~275 s on two threads, perf samples, 2026-12-24.)
  const int threads = w.step_threads();
#pragma omp parallel num_threads(threads)
  {
    std::vector<double> scratch(H);
#pragma omp for schedule(static)
    for (size_t k = 0; k < np; ++k) {
      if (!(C.flags[k] & kActive)) continue;
      const int32_t i = C.i[k], j = C.j[k];
      const ContactModel& m = w.models[C.model[k]];
      const double* params = m.params(C.param_set[k]);
      const Vec3& n = C.normal[k];
      creepdem_contact_input in = law_input(i, j, n, C.overlap[k], dt);
      in.bonded = (C.flags[k] & kBonded) ? 1 : 0;
      auto probe = [&](double d_overlap, const Vec3& shear) {
        std::copy_n(C.history.data() + k * H, H, scratch.data());
        creepdem_contact_input q = in;
        q.overlap += d_overlap;
        q.overlap_rate = d_overlap / dt;
        for (int d = 0; d < 3; ++d) q.shear_velocity[d] = shear[d] / dt;
        creepdem_contact_output out{};
        m.info->contact->compute(params, &q, scratch.data(), &out);
        return std::make_pair(out.normal_force, Vec3(out.shear_force[0], out.shear_force[1], out.shear_force[2]));
      };
      const auto [fn0, fs0] = probe(0, Vec3::Zero());
      const auto [fn1, fs1_unused] = probe(opt_.probe, Vec3::Zero());
      (void)fs1_unused;
      Vec3 t = n.unitOrthogonal();
      const auto [fn2_unused, fs2] = probe(0, opt_.probe * t);
      (void)fn2_unused;
      Linearised& li = lin[k];
      li.an = fn0;
      li.bn = (fn1 - fn0) / opt_.probe;
      const double bs = (fs2 - fs0).dot(t) / opt_.probe;
      const Vec3 fs_plane = fs0 - fs0.dot(n) * n;
      li.f0 = -fn0 * n + fs_plane;
      // Normal: F_i = -(an + bn dun) n with dun = -(n . dd), so the normal part of Kc is bn n n^T.
      li.kc = li.bn * n * n.transpose() + bs * (Mat3::Identity() - n * n.transpose());
      use[k] = 1;
      lin_valid[k] = 1;
    }
  }
  // Near pairs (in the neighbour list, not touching): a step that moves two bodies into each other would
  // otherwise bury a contact it never saw, whose force appears only after the commit (an out-of-balance
  // force of a fresh contact's stiffness times the overlap, seen as the platen stress drifting off its target).
  // Each is a potential contact with the normal stiffness a fresh contact has over dt and no shear, so its
  // force is bn (dun - gap); it enters the active set when the solution closes it.
#pragma omp parallel num_threads(threads)
  {
    std::vector<double> fresh(H);
#pragma omp for schedule(static)
    for (size_t k = 0; k < np; ++k) {
      if ((C.flags[k] & kActive) || (C.flags[k] & kBonded)) continue;
      const int32_t i = C.i[k], j = C.j[k];
      Vec3 n;
      double ov;
      if (j >= 0) {
        Vec3 d = P.pos[j] - P.pos[i];
        if (w.box.enabled) d += Vec3(C.image[0][k] * L[0], C.image[1][k] * L[1], C.image[2][k] * L[2]);
        const double dist = d.norm();
        if (!(dist > 0)) continue;
        ov = P.radius[i] + P.radius[j] - dist;
        n = d / dist;
      } else {
        const Wall& wl = w.walls[-j - 1];
        if (!wl.enabled) continue;
        ov = P.radius[i] - (P.pos[i] - wl.point).dot(wl.normal);
        n = -wl.normal;
      }
      const ContactAssignment& a = j < 0 ? w.wall_assign[P.phase[i]] : w.particle_assign[P.phase[i]][P.phase[j]];
      if (a.model < 0 || ov > 0) continue;
      const ContactModel& m = w.models[a.model];
      const double* params = m.params(a.param_set);
      creepdem_contact_input in = law_input(i, j, n, opt_.probe, dt);
      in.overlap_rate = opt_.probe / dt;
      std::fill(fresh.begin(), fresh.end(), 0.0);
      m.info->contact->init_history(params, &in, fresh.data());
      creepdem_contact_output out{};
      m.info->contact->compute(params, &in, fresh.data(), &out);
      const double bn = out.normal_force / opt_.probe;
      if (!(bn > 0) || !std::isfinite(bn)) continue;
      Linearised& li = lin[k];
      li.an = bn * ov;  // ov <= 0: the gap
      li.bn = bn;
      li.f0 = -li.an * n;
      li.kc = bn * n * n.transpose();
      normal[k] = n;
      overlap[k] = ov;
      lin_valid[k] = 1;
      potential[k] = 1;
    }
  }

  QuasiStaticStats stats;
  stats.dofs = size_t(ndof);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(ndof);
  // Every linearised contact enters K, a released one with zero weight, so that K keeps one sparsity
  // pattern through the active-set passes and from step to step: the factorisation's ordering and symbolic
  // analysis are then done once (see solve). Its bodies, lever arms and loaded wall are fixed for the step.
  std::vector<ContactLink> links;
  std::vector<Mat3> link_kc;
  std::vector<Vec3> link_f0;
  std::vector<int64_t> link_pair;  // the pair each link is
  for (size_t k = 0; k < np; ++k) {
    if (!lin_valid[k]) continue;
    const int32_t i = C.i[k], j = C.j[k];
    const Vec3& n = normal[k];
    const double half = 0.5 * overlap[k];
    const Vec3 contact = P.pos[i] + (P.radius[i] - half) * n;
    ContactLink c;
    c.body_i = body_of[i];
    c.arm_i = contact - body_centre(i);
    Vec3 known = Vec3::Zero();  // prescribed displacement of j's side (moving walls)
    if (j >= 0) {
      c.body_j = body_of[j];
      // j's centre seen from i's side of a periodic boundary: use the lever arm from j's own centre.
      c.arm_j = P.clump[j] >= 0 ? Vec3(P.pos[j] - body_centre(j) - (P.radius[j] - half) * n)
                                : Vec3(-(P.radius[j] - half) * n);
    } else {
      const int wall = -j - 1;
      if (wall_dof[wall] >= 0) c.wall = wall_dof[wall] - 6 * nb, c.wall_normal = w.walls[wall].normal;
      else known = w.walls[wall].velocity * dt;
    }
    links.push_back(c);
    link_kc.push_back(lin[k].kc);
    link_f0.push_back(lin[k].f0 + lin[k].kc * known);
    link_pair.push_back(int64_t(k));
  }
  if (!assembly_) assembly_ = std::make_unique<StiffnessAssembly>();
  assembly_->layout(nb, int(loads.size()), links);
  std::vector<double> weight(links.size());
  Eigen::VectorXd f;
  for (int pass = 0; pass < opt_.active_set_passes; ++pass) {
    size_t in_use = 0;
    for (size_t l = 0; l < links.size(); ++l) {
      const bool used = use[size_t(link_pair[l])];
      weight[l] = used ? 1.0 : 0.0;
      in_use += used;
    }
    assembly_->assemble(links, link_kc, link_f0, weight, f);
    Eigen::SparseMatrix<double>& K = assembly_->matrix();
    // External loads: gravity on bodies, the prescribed stress on loaded walls (pushing along their normal).
    if (w.settings.gravity.squaredNorm() > 0) {
      for (size_t p = 0; p < P.size(); ++p)
        if (P.clump[p] < 0 && body_of[p] >= 0) f.segment<3>(6 * body_of[p]) += P.mass[p] * w.settings.gravity;
      for (size_t c = 0; c < w.clumps.size(); ++c)
        f.segment<3>(6 * (first_clump + int(c))) += w.clumps[c].mass * w.settings.gravity;
    }
    for (size_t l = 0; l < loads.size(); ++l) f[6 * nb + int(l)] += loads[l].stress * loads[l].area;

    // A body with no stiff direction (a floating sphere; the specimen's free lateral rigid modes on
    // frictionless platens) would make K singular: tie every DOF to its place with a spring many orders
    // softer than the contacts, which changes the answer by that ratio only. Rotations are also tied by
    // spin_regularisation of their own stiffness: a sphere held by one or two contacts has a free spin whose
    // direction turns as it moves, and a kept factor that holds it by 1e-10 only is no preconditioner for the
    // next step's K (seen: the quick specimen factorised 65 times in its 65 steps without safe points; 32
    // times with this tie and solve's changed-body blocks; twice given 300 iterations). Its end strain moved
    // by -0.15%, the same for ties of 1e-6 and 1e-4: what changed is that free spins no longer swing up to
    // the step cap, not a stiffness. Weaker ties move the start of the ramp, where the specimen springs back
    // under almost no load and loose clumps under the platen set its height (1e-7: 2.6% at 10 s, 0.67% at 3 h;
    // bench/README.md "Why the ramp's start has no unique answer"): the tie picks one of many near-equilibria.
    double* entry = K.valuePtr();
    Eigen::VectorXd diag(ndof);
    for (int d = 0; d < ndof; ++d) diag[d] = entry[assembly_->diagonal_entry(d)];
    double mean_t = 0, mean_r = 0;
    int cnt_t = 0, cnt_r = 0;
    for (int d = 0; d < 6 * nb; ++d) {
      const double v = diag[d];
      if (v > 0) (d % 6 < 3 ? (mean_t += v, ++cnt_t) : (mean_r += v, ++cnt_r));
    }
    mean_t = cnt_t ? mean_t / cnt_t : 1.0;
    mean_r = cnt_r ? mean_r / cnt_r : 1.0;
    for (int d = 0; d < 6 * nb; ++d)
      entry[assembly_->diagonal_entry(d)] +=
          d % 6 < 3 ? 1e-10 * mean_t : 1e-10 * mean_r + opt_.spin_regularisation * diag[d];
    for (size_t l = 0; l < loads.size(); ++l) entry[assembly_->diagonal_entry(6 * nb + int64_t(l))] += 1e-10 * mean_t;

    walls_ = Eigen::Index(loads.size());
    solve(K, f, dt, pass, !advance_time, q, stats);
    stats.contacts = in_use;
    stats.active_set_passes = pass + 1;
    // Active set: an unbonded contact whose predicted normal force is tensile is released, one released or a
    // near pair that the predicted motion presses is taken (back) in, and we re-solve until nothing changes.
    // Every step starts from the touching contacts. Releasing is not final (a contact released in an early
    // pass is often pressed again once its neighbours let go; leaving it out gave out-of-balance forces of
    // its whole load); so that passes cannot cycle, a pair changes its state at most twice per step.
    size_t released = 0, closed = 0;
    const double switch_force = opt_.switch_tolerance * load;
    // Each pair's decision is its own (the counts are integers: any order gives them), so the threads share them.
#pragma omp parallel for schedule(static) num_threads(threads) reduction(+ : released, closed)
    for (size_t k = 0; k < np; ++k) {
      if (!lin_valid[k] || (C.flags[k] & kBonded) || flips[k] >= 2) continue;
      const int32_t i = C.i[k], j = C.j[k];
      const Vec3& n = normal[k];
      const double half = 0.5 * overlap[k];
      const Vec3 contact = P.pos[i] + (P.radius[i] - half) * n;
      Vec3 di = Vec3::Zero(), dj = Vec3::Zero();
      if (body_of[i] >= 0) di = point_map(contact - body_centre(i)) * q.segment<6>(6 * body_of[i]);
      if (j >= 0 && body_of[j] >= 0) {
        const Vec3 arm_j = P.clump[j] >= 0 ? Vec3(P.pos[j] - body_centre(j) - (P.radius[j] - half) * n)
                                           : Vec3(-(P.radius[j] - half) * n);
        dj = point_map(arm_j) * q.segment<6>(6 * body_of[j]);
      } else if (j < 0) {
        const int wall = -j - 1;
        dj = wall_dof[wall] >= 0 ? Vec3(w.walls[wall].normal * q[wall_dof[wall]]) : Vec3(w.walls[wall].velocity * dt);
      }
      const double dun = -n.dot(dj - di);
      // A band of +-switch_force around zero: contacts that carry next to nothing either way keep their
      // state, or they flicker open and shut from step to step and cost a pass each time.
      const double predicted = lin[k].an + lin[k].bn * dun;
      if (!use[k] && predicted > switch_force) use[k] = 1, ++closed, ++flips[k];
      else if (use[k] && predicted < -switch_force) use[k] = 0, ++released, ++flips[k];
    }
    stats.released += released;
    stats.closed += closed;
    if (released == 0 && closed == 0) break;
  }
  last_solution_ = q;
  last_dt_ = dt;
  // A body held by next to nothing (a rattler, a clump on one or two contacts) sits in a soft mode of K and
  // can be given a large motion by a small out-of-balance force; moving it through its neighbours in one
  // step would bury contacts the step never saw (they are detected at the start of the next). Such motion is
  // not creep (a well-held body moves ~1e-4 of a radius per step here), so each body's step is capped at
  // max_step_fraction of the mean radius in translation and max_step_rotation radians in rotation.
  double mean_radius = 0;
  for (size_t p = 0; p < P.size(); ++p) mean_radius += P.radius[p];
  mean_radius = P.size() ? mean_radius / double(P.size()) : 0.0;
  const auto cap = [&](Eigen::Ref<Eigen::VectorXd> qb) {
    const double u = qb.head<3>().norm(), r = qb.tail<3>().norm();
    const double s = std::min({1.0, u > 0 ? opt_.max_step_fraction * mean_radius / u : 1.0,
                               r > 0 ? opt_.max_step_rotation / r : 1.0});
    if (s < 1.0) qb *= s, ++stats.capped;
  };
  for (int b = 0; b < nb; ++b) cap(q.segment(6 * b, 6));
  // A loaded wall can be as loosely held: at the end of an unloading ramp to a 1% seating stress the solve
  // threw a platen 28.6 m through the quick specimen. The same cap keeps it to a few micrometres, and the
  // step's corrections and halvings then find its equilibrium.
  const double wall_cap = opt_.max_step_fraction * mean_radius;
  for (size_t l = 0; l < loads.size(); ++l) {
    double& u = q[6 * nb + int(l)];
    if (std::abs(u) > wall_cap) u = std::copysign(wall_cap, u), ++stats.capped;
  }

  // Commit: move bodies and walls by the solution, with velocities dq/dt, and run the ordinary force loop
  // so every contact law advances its history over dt exactly as in an explicit step.
  for (size_t p = 0; p < P.size(); ++p) {
    if (P.clump[p] >= 0 || body_of[p] < 0) continue;
    const auto qb = q.segment<6>(6 * body_of[p]);
    P.pos[p] += qb.head<3>();
    P.vel[p] = qb.head<3>() / dt;
    P.omega[p] = qb.tail<3>() / dt;
  }
  for (size_t c = 0; c < w.clumps.size(); ++c) {
    Clump& cl = w.clumps[c];
    const auto qb = q.segment<6>(6 * (first_clump + int(c)));
    cl.pos += qb.head<3>();
    cl.vel = qb.head<3>() / dt;
    const Vec3 rot = qb.tail<3>();
    cl.omega = rot / dt;
    if (rot.norm() > 0) cl.orientation = (Quat(Eigen::AngleAxisd(rot.norm(), rot.normalized())) * cl.orientation).normalized();
  }
  w.sync_clump_members();
  std::vector<Vec3> wall_velocity(w.walls.size());
  for (size_t k = 0; k < w.walls.size(); ++k) {
    Wall& wl = w.walls[k];
    wall_velocity[k] = wl.velocity;
    const Vec3 move = wall_dof[k] >= 0 ? Vec3(wl.normal * q[wall_dof[k]]) : Vec3(wl.velocity * dt);
    wl.point += move;
    wl.velocity = move / dt;
  }
  if (advance_time) w.time += dt;
  w.compute_forces();
  // Quasi-static: no motion carries over; walls get back their prescribed velocities.
  for (size_t p = 0; p < P.size(); ++p) P.vel[p].setZero(), P.omega[p].setZero();
  for (auto& cl : w.clumps) cl.vel.setZero(), cl.omega.setZero();
  w.sync_clump_members();
  for (size_t k = 0; k < w.walls.size(); ++k) w.walls[k].velocity = wall_dof[k] >= 0 ? Vec3::Zero() : wall_velocity[k];
  if (advance_time) ++w.step_count;

  double worst = 0;
  for (size_t p = 0; p < P.size(); ++p)
    if (P.clump[p] < 0 && body_of[p] >= 0) worst = std::max(worst, (P.force[p] + P.mass[p] * w.settings.gravity).norm());
  for (const auto& cl : w.clumps) worst = std::max(worst, (cl.force + cl.mass * w.settings.gravity).norm());
  stats.residual_after = worst;
  for (const auto& l : loads) {
    const Wall& wl = w.walls[l.wall];
    stats.load_error = std::max(stats.load_error, std::abs(-wl.force.dot(wl.normal) - l.stress * l.area));
  }
  return stats;
}

}  // namespace creepdem
