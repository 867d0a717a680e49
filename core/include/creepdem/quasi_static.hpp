// A quasi-static creep integrator for bonded viscoelastic networks: time steps set by accuracy, not by the
// critical step of an explicit scheme.
//
// Each step solves static equilibrium at the end of the step. Over a step of length dt every contact law in
// use is affine in the end-of-step relative displacement (the Burger's elements are integrated exactly for a
// displacement ramp; a linear spring is trivially so), so the contact force is F = a + b du with a the force
// the contact would carry if nothing moved (the relaxed force) and b its effective stiffness over dt. Both
// are measured by calling the contact plugin itself on a copy of the contact's history (no plugin needs to
// know about this solver). The assembled system K dq = f (6 DOF per body: translation and rotation; one per
// loaded wall) is solved by a sparse Cholesky factorisation (robust when rattlers and near-free clumps make K
// badly conditioned) when its predicted size fits direct_max_bytes, or else by conjugate gradients. The step
// is then committed through the ordinary force loop (velocities dq/dt over dt), so the plugins' histories
// advance exactly as in an explicit run.
// Unbonded contacts that would pull are released (active set) and the step re-solved.
#pragma once
#include <creepdem/world.hpp>

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace creepdem {

// A wall moved by a prescribed compressive stress over an area (the loading platen), instead of held.
struct WallLoad {
  int wall = -1;
  double stress = 0;  // Pa, compressive > 0
  double area = 0;    // m^2
};

struct QuasiStaticOptions {
  double cg_tolerance = 1e-9;  // relative residual of the conjugate-gradient solve
  int cg_max_iterations = 20000;
  // Direct (sparse Cholesky) solve when the factor, as its symbolic analysis predicts it, takes at most this
  // many bytes (0: half the machine's physical memory) and K has at most direct_max_dofs unknowns; conjugate
  // gradients otherwise.
  double direct_max_bytes = 0;
  int direct_max_dofs = 20000000;
  // From this many unknowns on (and when the build has hypre), conjugate gradients preconditioned by an
  // algebraic multigrid V-cycle instead of a sparse factorisation: on the full-fidelity specimen (723,643
  // unknowns) the factor takes 9.3 GB and 116-409 s, and a kept factor stops preconditioning once contacts open
  // and close; a multigrid set-up took 1.5 s there and 39 cycles reached 1e-5 in 14 s. Below it the factorisation
  // is faster (11,215 unknowns: 94 cycles to 1e-5 against one 0.05 s factorisation).
  int multigrid_min_dofs = 200000;
  // Relative residual of a main (time-advancing) solve with the multigrid preconditioner: the V-cycles reduce
  // the residual 1e4-fold in ~20 iterations, then slowly (the soft modes of loosely held bodies, which the step
  // cap bounds anyway); on the quick specimen, main solves accepted at 1e-4 moved the curve by 1.2e-5 of its
  // strain. cg_tolerance (1e-9) is out of reach (500 cycles got 1e-8 on 11,215 unknowns). On creep_validation
  // with 1 mm mortar in 20 x 20 x 40 mm (one thread, 2026-12-23), against main solves to 1e-6: 1e-3 and 1e-4
  // both within 0.01% of strain from 10 s on (0.34% and 0.31% in the ramp's first second, whose answer is not
  // unique: README "Quasi-static creep"), 1e-2 0.14%; loading 75 s at 1e-3, 102 s at 1e-4, 238 s at 1e-6.
  double multigrid_tolerance = 1e-3;
  // ... and of an equilibrium correction with it. A correction's right-hand side is the out-of-balance force
  // left after the commit, most of it on loosely held bodies, whose soft modes are what a V-cycle reduces
  // slowest: on the full-fidelity specimen two corrections to 1e-4 took ~190 iterations each against 39 for the
  // main solve. A correction is a Newton iteration checked by the platen's load error afterwards (another
  // correction, or a halving, follows when it is not enough), so a 100-fold reduction does its job.
  double multigrid_correction_tolerance = 1e-2;
  int multigrid_max_iterations = 400;
  // A hierarchy not set up from the solve's K (kept or refreshed) gets this many times the iterations that the
  // rate of convergence of its first solve predicts for the residual at hand (plus 10); a solve that needs more
  // sets it up again from its own K and goes on from where it is.
  double multigrid_resetup_ratio = 2.0;
  // Main solves set up a hierarchy of their own K every time instead of keeping one, unless they refresh it
  // (below; corrections keep theirs, by the rule above): from one step to the next dt and the contact set
  // change, and a kept hierarchy needed about twice the iterations of a fresh one, while a set-up costs about
  // three iterations. creep_validation with 1 mm mortar on one thread (bench/README.md): 12 x 12 x 24 mm 2,763 ->
  // 1,399 iterations, loading 12.8 -> 8.5 s; 20 x 20 x 40 mm 4,208 -> 2,526 iterations, 144 -> 102 s; full
  // fidelity (two threads) 8,010 -> 3,410 iterations, loading 72 -> 21 min.
  bool multigrid_setup_every_main_solve = true;
  // Main solves (and, separately, corrections) refresh the hierarchy they have from their own K (AmgPreconditioner::
  // refresh: every level's matrix recomputed as P^T A P through the interpolations kept, on all the threads), set
  // up anew only when a solve needs more iterations than multigrid_resetup_ratio allows. hypre's coarsening and
  // interpolation run on one core and are most of a set-up (1.1-1.2 s at full fidelity on two threads, 1.5-1.6 s
  // on one); a refresh took 0.7 s there, and ~0.5 s since its Galerkin product reads only the rows of A that a
  // coarse row needs and its copy of K reuses its buffers (sparse_product.hpp, amg_preconditioner.cpp).
  // creep_validation at full fidelity from the specimen cache (2026-12-25, bench/README.md "Refreshed
  // hierarchies by default"): loading 240.2 s on two threads against 257.8-273.6 s with set-ups, 387.9 s on one
  // against 405.6-430.7 s; 2,518 iterations against 2,680, 16 corrections against 11, 5 set-ups and 80 refreshes
  // against 68 set-ups. (Off until then: with the slower refresh the whole run gained on two threads but lost on
  // one, 493.6 s against 459-470 s of loading, bench/README.md "Creep time to solution", eleventh full run.)
  bool multigrid_refresh_main = true;
  bool multigrid_refresh_corrections = true;
  // The V-cycle is ours, over hypre's hierarchy, smoothed by second-order Chebyshev polynomials (products with
  // the matrices, which run at the memory's speed and on every thread: core/src/chebyshev_vcycle.hpp), instead
  // of hypre's own with l1-Gauss-Seidel sweeps (a row at a time on one core: perf put a sweep at ~4.5 times a
  // product with K). One main solve of the full-fidelity specimen to 1e-3 from zero: 91 iterations in 6.3-7.2 s
  // on two threads (11.1 s on one) against 69 in 19.1-19.3 s (bench/README.md "Creep time to solution").
  bool multigrid_chebyshev = true;
  // Fill-reducing ordering of the factor: AMD below this many unknowns, METIS nested dissection from it on.
  int metis_min_dofs = 100000;
  // Conjugate-gradient iterations, preconditioned by the factor of an earlier step, before refactorising.
  int refactor_iterations = 12;
  // ... or more where a factorisation costs more: refactor_effort x (flops of the factorisation / flops of one
  // solve), up to refactor_iterations_max.
  double refactor_effort = 0.05;
  int refactor_iterations_max = 200;
  // An equilibrium correction is accepted from the kept factor's conjugate gradients once their relative
  // residual is below this, without factorising its own K.
  double correction_tolerance = 1e-4;
  // A body whose diagonal stiffness is this factor above or below the one the kept factor was made with (a
  // contact opened or closed on a body that had none or only that one) is preconditioned by its own 6 x 6
  // block of K instead of the factor (see solve).
  double changed_ratio = 1e3;
  // Each rotation is also tied to its place by this fraction of its own stiffness (see advance).
  double spin_regularisation = 1e-4;
  // Largest step of one body (soft modes): this fraction of the mean particle radius in translation, and
  // max_step_rotation radians.
  double max_step_fraction = 0.05;
  double max_step_rotation = 0.05;
  // Equilibrium corrections after a step: while the force on a loaded wall is off its load by more than this
  // fraction of the total wall load, the step's motion is corrected by an instantaneous (elastic) solve from
  // the committed state, at most max_corrections times. (The walls, not every body: a rattler held by one
  // contact has no equilibrium to find, and chasing it would cost every step.)
  double residual_tolerance = 0.002;
  int max_corrections = 4;
  // A step whose wall is still off its load by more than this fraction of it after its corrections is undone
  // and taken as two halves, at most max_halvings times over.
  double reject_tolerance = 0.01;
  int max_halvings = 6;
  // A half whose wall is still off by at least this fraction of what the whole step left is kept, not halved
  // again: the step's length is not what leaves the force (seen: the quick specimen's first ramp piece of 0.03 s
  // left 0.0652 N off a 0.27 N load, and each of six halvings 0.0652-0.0655 N: a springback residual that no
  // step removes). 0 keeps halving to max_halvings.
  double futile_halving_ratio = 0.9;
  // Solves per step with the unbonded contacts' states updated from the last solution (released when
  // predicted in tension, taken in when a near pair is predicted to close). 1: a contact's state is the one
  // it has at the start of the step, and what a change within the step does is left to the corrections. On the
  // quick creep_validation specimen (3 h, adaptive steps) 1 pass took 16 s and 2 passes 30 s, with end strains
  // within 0.1% of each other and within 0.4% of 380 fixed 30 s steps at every output time; 3 passes cost
  // 80 s (the extra passes chase contacts that flicker open and shut).
  int active_set_passes = 1;
  // An unbonded contact opens (or a near pair closes) in the active set only when its predicted force is
  // beyond this fraction of the wall load in tension (compression).
  double switch_tolerance = 1e-3;
  double probe = 1e-9;  // m: displacement used to measure each contact's effective stiffness (exact when affine)
};

struct QuasiStaticStats {
  int cg_iterations = 0;  // 0 with the direct solver
  double cg_error = 0;    // relative residual of the linear solve (either solver)
  bool direct = false;
  bool multigrid = false;   // conjugate gradients preconditioned by algebraic multigrid (multigrid_min_dofs)
  int multigrid_setups = 0;  // multigrid hierarchies built this step
  int multigrid_refreshes = 0;  // ... and refreshed from a new K (QuasiStaticOptions::multigrid_refresh_main)
  double multigrid_seconds = 0;  // their wall time, set-ups and refreshes
  int factorisations = 0;  // sparse factorisations this step (0: an earlier factor preconditioned CG)
  int active_set_passes = 1;  // solves taken (see QuasiStaticOptions::active_set_passes)
  size_t dofs = 0, contacts = 0, released = 0;
  size_t closed = 0;  // near pairs or released contacts the step's motion pressed (taken into the active set)
  size_t capped = 0;  // bodies whose step was capped at max_step_fraction (soft modes: rattlers)
  int corrections = 0;  // equilibrium corrections after the step (see residual_tolerance)
  int halvings = 0;     // steps undone and taken as two halves (see reject_tolerance)
  double factor_bytes = 0;     // size of the newest sparse factor (0: none made this step)
  double factor_seconds = 0;   // wall time of this step's factorisations (analysis included)
  double factor_over_solve = 0;  // the newest factor's flops / the flops of one solve with it
  double residual_after = 0;  // max out-of-balance force on a body after the commit, N (rattlers, slip)
  double load_error = 0;      // largest |force on a loaded wall - its load| after the commit, N
};

// True when this build has the multigrid preconditioner (hypre).
bool multigrid_available();

class AmgPreconditioner;
class StiffnessAssembly;

class QuasiStaticSolver {
 public:
  QuasiStaticSolver(World& world, QuasiStaticOptions options = {});
  ~QuasiStaticSolver();
  // Advances the world by dt in equilibrium with `loads` (other walls held in place).
  QuasiStaticStats step(double dt, const std::vector<WallLoad>& loads);

 private:
  // One linearised solve and commit over dt; time and step count advance only with advance_time.
  QuasiStaticStats advance(double dt, const std::vector<WallLoad>& loads, bool advance_time, double load);
  QuasiStaticStats step_within(double dt, const std::vector<WallLoad>& loads, double load, int depth,
                               double whole_step_error);
  void solve(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& f, double dt, int pass, bool correction,
             Eigen::VectorXd& q, QuasiStaticStats& stats);
  World& w_;
  QuasiStaticOptions opt_;
  void solve_multigrid(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& f, bool correction,
                       Eigen::VectorXd& q, QuasiStaticStats& stats);
  // Multigrid hierarchies of earlier Ks (see solve_multigrid): [0] for main solves (K over the step), [1] for
  // equilibrium corrections (the instantaneous, elastic K: a matrix of other stiffnesses).
  struct Multigrid {
    std::unique_ptr<AmgPreconditioner> cycle;
    double rate = 0;  // log of the residual's reduction per iteration in the first solve after its set-up
  };
  Multigrid multigrid_[2];
  Eigen::VectorXd main_solution_;  // the last main solve's answer: the next main solve's first guess
  struct Factor;                     // the sparse factorisation (CHOLMOD when built with it, else Eigen's)
  struct FactorDeleter {
    void operator()(Factor* f) const;
  };
  std::unique_ptr<Factor, FactorDeleter> factor_;  // of an earlier step's (or pass's) K
  Eigen::Index factor_rows_ = 0;
  Eigen::VectorXd factor_diag_;  // K's diagonal when the kept factor was made
  double factor_over_solve_ = 0;  // flops of its factorisation / flops of one solve with it
  Eigen::Index walls_ = 0;       // loaded-wall unknowns at the end of K (one each, after the bodies' six)
  std::vector<int> pattern_outer_, pattern_inner_;  // K's sparsity pattern the factor was analysed for
  bool direct_refused_ = false;  // the factor was predicted above direct_max_bytes: conjugate gradients from then on
  Eigen::VectorXd last_solution_;  // warm start: creep increments change slowly from step to step
  std::unique_ptr<StiffnessAssembly> assembly_;  // K's pattern for this step, and its values (see advance)
  std::vector<std::unique_ptr<World>> snapshots_;  // states before a step, one per halving depth (see step_within)
  double last_dt_ = 1;
};

}  // namespace creepdem
