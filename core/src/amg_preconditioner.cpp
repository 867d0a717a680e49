#include "amg_preconditioner.hpp"

#include "body_order.hpp"
#include "chebyshev_vcycle.hpp"
#include "sparse_product.hpp"

#include <creepdem/errors.hpp>
#include <creepdem/ranks.hpp>
#include <fmt/format.h>

#ifdef CREEPDEM_WITH_HYPRE
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <HYPRE.h>
#include <HYPRE_parcsr_ls.h>
// The hierarchy's levels (hypre_ParAMGData), for our own cycle; hypre's internal headers use C idioms that
// C++20 deprecates.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wvolatile"
#include <_hypre_parcsr_ls.h>
#pragma GCC diagnostic pop
#include <mpi.h>
#include <omp.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <numeric>
#include <vector>
#endif

namespace creepdem {

#ifdef CREEPDEM_WITH_HYPRE
namespace {
// hypre needs MPI initialised (even for one process) and its own HYPRE_Init: done once, on first use, so that a
// run that never solves a large specimen never touches MPI (ranks.cpp initialises it only under a launcher).
void init_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    ranks::size();  // under a launcher (mpirun, srun) MPI is initialised there, for the sweep's ranks
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) {
      // A plain run is an MPI singleton; "isolated" keeps Open MPI from starting its daemon (orted) for it,
      // which outlived the run's output pipe under ctest.
      setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
      int provided = 0;
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
      // Finalised at exit unless someone (ranks::finalize) already did.
      std::atexit([] {
        int fin = 0;
        MPI_Finalized(&fin);
        if (!fin) MPI_Finalize();
      });
    }
    HYPRE_Init();
  });
}
// A matrix of hypre's hierarchy as our cycle reads it (one process: its off-diagonal part is empty).
ChebyshevVCycle::CsrView view_of(hypre_ParCSRMatrix* M) {
  hypre_CSRMatrix* d = hypre_ParCSRMatrixDiag(M);
  ChebyshevVCycle::CsrView v;
  v.rows = hypre_CSRMatrixNumRows(d), v.cols = hypre_CSRMatrixNumCols(d);
  v.nnz = hypre_CSRMatrixNumNonzeros(d);
  v.outer = hypre_CSRMatrixI(d), v.inner = hypre_CSRMatrixJ(d), v.value = hypre_CSRMatrixData(d);
  return v;
}
std::vector<ChebyshevVCycle::CsrView> interpolations(hypre_ParAMGData* data) {
  std::vector<ChebyshevVCycle::CsrView> P;
  for (int l = 0; l + 1 < hypre_ParAMGDataNumLevels(data); ++l) P.push_back(view_of(hypre_ParAMGDataPArray(data)[l]));
  return P;
}
void check(HYPRE_Int code, const char* what) {
  if (code != 0) {
    char text[256] = {0};
    HYPRE_DescribeError(code, text);
    HYPRE_ClearAllErrors();
    throw Error(fmt::format("multigrid preconditioner (hypre): {} failed: {}", what, text));
  }
}
}  // namespace

struct AmgPreconditioner::Impl {
  hypre_ParCSRMatrix* A = nullptr;  // K in hypre's numbering (hypre_matrix)
  HYPRE_IJVector b_ij = nullptr, x_ij = nullptr;
  HYPRE_ParVector b = nullptr, x = nullptr;
  HYPRE_Solver amg = nullptr;
  Eigen::Index n = 0;
  std::vector<HYPRE_BigInt> index;  // 0 .. n-1: the rows of K and of a vector, for hypre's IJ calls
  std::vector<int> unknown;  // hypre's row i is K's unknown[i] (body_order.hpp)
  std::vector<int> position;  // ... and K's unknown j is hypre's row position[j]
  Eigen::Index walls = 0;
  // AmgSmoother::chebyshev: our cycle over hypre's hierarchy (chebyshev_vcycle.hpp) instead of hypre's own.
  std::unique_ptr<ChebyshevVCycle> ours;
  // After a refresh, the levels' matrices our cycle runs on (hypre's interpolations, their transposes kept).
  std::vector<CsrMatrix> refreshed, transposed;

  // The finest level is K in the bodies' new order (whole bodies, walls last): 6 x 6 blocks but the walls'.
  int bodies() const { return (n - walls) % 6 == 0 ? int((n - walls) / 6) : 0; }
  // K's rows and columns in hypre's numbering, written into row (n + 1 starts), col and entry (K's entry count
  // each): each row's entries in K's order, the rows on all the threads. With diagonal_first, each row's diagonal
  // entry is swapped with its first, which is where hypre's assembly puts it (see hypre_matrix).
  void write_in_hypre_order(const Eigen::SparseMatrix<double>& K, int* row, int* col, double* entry,
                            bool diagonal_first) const {
    const int *outer = K.outerIndexPtr(), *inner = K.innerIndexPtr();
    const double* value = K.valuePtr();
    row[0] = 0;
    for (Eigen::Index r = 0; r < n; ++r) {
      const int old = unknown[size_t(r)];
      row[r + 1] = row[r] + outer[old + 1] - outer[old];
    }
#pragma omp parallel for schedule(static)
    for (Eigen::Index r = 0; r < n; ++r) {
      const int old = unknown[size_t(r)];
      const int first = row[r];
      int to = first;
      for (int k = outer[old]; k < outer[old + 1]; ++k, ++to) {
        col[to] = position[size_t(inner[k])];
        entry[to] = value[k];
      }
      if (!diagonal_first) continue;
      for (int k = first; k < to; ++k) {
        if (col[k] != int(r)) continue;
        std::swap(col[k], col[first]);
        std::swap(entry[k], entry[first]);
        break;
      }
    }
  }
  // K in hypre's numbering as compressed rows of ours, written into `a` (its buffers reused when large enough).
  void in_hypre_order(const Eigen::SparseMatrix<double>& K, CsrMatrix& a) const {
    a.rows = a.cols = int(n);
    a.outer.resize(size_t(n) + 1), a.inner.resize(size_t(K.nonZeros())), a.value.resize(size_t(K.nonZeros()));
    write_in_hypre_order(K, a.outer.data(), a.inner.data(), a.value.data(), false);
  }
  // K in hypre's numbering as hypre's own matrix, its arrays written here by all the threads, straight from K:
  // hypre's assembly (HYPRE_IJMatrixSetValues) copies row by row on one core, from a copy of K in the new
  // numbering (full fidelity, two threads: a set-up took 1.57 s that way, 1.38 s this way, 0.13 s of it here).
  // The entries as that assembly leaves them, so that the hierarchy is the same to the bit: each row in K's
  // order but for its diagonal entry, which is swapped with the row's first (hypre's smoothers and interpolations
  // read the diagonal there). AmgPreconditioner::matches_hypre_assembly checks it against the assembly.
  hypre_ParCSRMatrix* hypre_matrix(const Eigen::SparseMatrix<double>& K) const {
    HYPRE_BigInt starts[2] = {0, HYPRE_BigInt(n)};
    hypre_ParCSRMatrix* M =
        hypre_ParCSRMatrixCreate(MPI_COMM_SELF, HYPRE_BigInt(n), HYPRE_BigInt(n), starts, starts, 0,
                                 HYPRE_Int(K.nonZeros()), 0);
    if (!M || hypre_ParCSRMatrixInitialize(M) != 0) {
      if (M) hypre_ParCSRMatrixDestroy(M);
      throw Error(fmt::format("multigrid preconditioner (hypre): a matrix of {} rows and {} entries could not be "
                              "made (out of memory?)",
                              n, K.nonZeros()));
    }
    hypre_CSRMatrix* d = hypre_ParCSRMatrixDiag(M);
    write_in_hypre_order(K, hypre_CSRMatrixI(d), hypre_CSRMatrixJ(d), hypre_CSRMatrixData(d), true);
    hypre_ParCSRMatrixSetNumNonzeros(M);
    hypre_ParCSRMatrixSetDNumNonzeros(M);
    return M;
  }
  mutable Eigen::VectorXd in, out;  // a vector in hypre's order

  void release() {
    ours.reset();
    refreshed.clear(), transposed.clear();
    if (amg) HYPRE_BoomerAMGDestroy(amg), amg = nullptr;
    if (A) hypre_ParCSRMatrixDestroy(A), A = nullptr;
    if (b_ij) HYPRE_IJVectorDestroy(b_ij), b_ij = nullptr, b = nullptr;
    if (x_ij) HYPRE_IJVectorDestroy(x_ij), x_ij = nullptr, x = nullptr;
    n = 0;
  }
  ~Impl() { release(); }

  HYPRE_IJVector make_vector(HYPRE_ParVector& par) const {
    HYPRE_IJVector v;
    check(HYPRE_IJVectorCreate(MPI_COMM_SELF, 0, HYPRE_BigInt(n - 1), &v), "vector creation");
    HYPRE_IJVectorSetObjectType(v, HYPRE_PARCSR);
    HYPRE_IJVectorInitialize(v);
    HYPRE_IJVectorAssemble(v);
    HYPRE_IJVectorGetObject(v, reinterpret_cast<void**>(&par));
    return v;
  }
};

bool AmgPreconditioner::available() { return true; }
AmgPreconditioner::AmgPreconditioner() : impl_(std::make_unique<Impl>()) { init_once(); }
AmgPreconditioner::~AmgPreconditioner() = default;
bool AmgPreconditioner::ready() const { return impl_->amg != nullptr; }
Eigen::Index AmgPreconditioner::rows() const { return impl_->n; }

void AmgPreconditioner::setup(const Eigen::SparseMatrix<double>& K, Eigen::Index walls, AmgSmoother smoother) {
  static_assert(sizeof(HYPRE_BigInt) == sizeof(int) && sizeof(HYPRE_Int) == sizeof(int),
                "hypre with 32-bit indices (Debian's libhypre-dev) is assumed");
  Impl& m = *impl_;
  m.release();
  const Eigen::Index n = K.rows();
  m.n = n;
  // K is symmetric: its column-major arrays are those of its rows, which is what hypre takes, renumbered so
  // that contacting bodies sit close in memory (body_order.hpp).
  m.walls = walls;
  m.unknown = reverse_cuthill_mckee_unknowns(K.outerIndexPtr(), K.innerIndexPtr(), n, walls);
  m.position.resize(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) m.position[size_t(m.unknown[size_t(i)])] = int(i);
  m.A = m.hypre_matrix(K);
  m.index.resize(size_t(n));
  std::iota(m.index.begin(), m.index.end(), HYPRE_BigInt(0));
  m.b_ij = m.make_vector(m.b);
  m.x_ij = m.make_vector(m.x);

  // Settings chosen on the full-fidelity specimen's first K (2026-12-18, one core, another run on the other):
  // strong threshold 0.6, HMIS coarsening, aggressive on the first level, extended+i interpolation truncated to
  // 2 entries a row, one l1-Gauss-Seidel sweep each way: set-up 1.5 s, 39 V-cycles to 1e-5 in 14 s. hypre's
  // other choices tried there: threshold 0.5 or 0.8, 3 or 4 entries a row, no aggressive level (38 cycles,
  // 35 s), Chebyshev smoothing (73 cycles), l1-Jacobi (304), one function instead of six (35 cycles, 34 s).
  // Counted in cycles Chebyshev lost; timed (2026-12-23, a ramp K of the full specimen, RCM order, to 1e-3) it
  // won: hypre's cycle with it (relax type 16) 96 cycles in 14.1-16.3 s against 69 in 19.1-19.3 s, and our own
  // cycle over the same hierarchy (AmgSmoother::chebyshev) 91 in 11.1 s on one thread, 6.3-7.2 s on two. hypre's
  // default order 2 and eigenvalue fraction 0.3 (in the specimen's order, hypre's cycle: order 1, 3 and 4 took 196,
  // 79 and 69 cycles, 20.7, 17.2 and 18.2 s against 17.9 s; fraction 0.2 and 0.5 88 and 145 cycles).
  HYPRE_BoomerAMGCreate(&m.amg);
  HYPRE_BoomerAMGSetNumFunctions(m.amg, 6);
  // hypre frees this array with the solver.
  auto* dof_func = static_cast<HYPRE_Int*>(std::malloc(sizeof(HYPRE_Int) * size_t(n)));
  for (Eigen::Index d = 0; d < n; ++d) dof_func[d] = d < n - walls ? HYPRE_Int(d % 6) : 0;
  HYPRE_BoomerAMGSetDofFunc(m.amg, dof_func);
  HYPRE_BoomerAMGSetStrongThreshold(m.amg, 0.6);
  HYPRE_BoomerAMGSetCoarsenType(m.amg, 10);
  HYPRE_BoomerAMGSetInterpType(m.amg, 6);
  HYPRE_BoomerAMGSetPMaxElmts(m.amg, 2);
  HYPRE_BoomerAMGSetAggNumLevels(m.amg, 1);
  // (With our own cycle hypre's smoother is never run: type 8 costs nothing to set up.)
  HYPRE_BoomerAMGSetRelaxType(m.amg, 8);
  HYPRE_BoomerAMGSetNumSweeps(m.amg, 1);
  HYPRE_BoomerAMGSetMaxIter(m.amg, 1);
  HYPRE_BoomerAMGSetTol(m.amg, 0.0);
  HYPRE_BoomerAMGSetPrintLevel(m.amg, 0);
  // hypre's set-up runs on one core (Debian's hypre has no OpenMP; and MPI is initialised for the main thread
  // only, so it runs on this one). Our cycle's finest level needs only K in hypre's numbering, which hypre reads
  // and leaves as it is (matches_hypre_assembly compares it after the set-up): on two threads or more it is
  // prepared beside hypre's set-up, on another thread, instead of after it.
  std::unique_ptr<ChebyshevVCycle> ours;
  if (smoother == AmgSmoother::chebyshev) ours = std::make_unique<ChebyshevVCycle>();
  HYPRE_Int code = 0;
  std::exception_ptr failed;  // (an exception must not leave a parallel region)
  const int team = ours && omp_get_max_threads() > 1 ? 2 : 1;
#pragma omp parallel num_threads(team)
  {
    if (omp_get_thread_num() == 0) code = HYPRE_BoomerAMGSetup(m.amg, m.A, m.b, m.x);
    if (ours && omp_get_thread_num() == team - 1) {
      omp_set_num_threads(1);  // on this thread alone: the other is hypre's
      try {
        ours->setup_finest(view_of(m.A), m.bodies());
      } catch (...) {
        failed = std::current_exception();
      }
    }
  }
  check(code, "multigrid set-up");
  if (failed) std::rethrow_exception(failed);
  auto* data = reinterpret_cast<hypre_ParAMGData*>(m.amg);
  const int levels = hypre_ParAMGDataNumLevels(data);
  // Our cycle solves its coarsest level densely: when hypre stopped coarsening early (a level cap, a matrix it
  // cannot coarsen), its own cycle serves instead.
  const int coarsest = hypre_CSRMatrixNumRows(hypre_ParCSRMatrixDiag(hypre_ParAMGDataAArray(data)[levels - 1]));
  if (ours && coarsest <= 2000) {
    std::vector<ChebyshevVCycle::CsrView> A(static_cast<size_t>(levels));
    for (int l = 0; l < levels; ++l) A[size_t(l)] = view_of(hypre_ParAMGDataAArray(data)[l]);
    m.ours = std::move(ours);
    m.ours->setup(A, interpolations(data), 2, 0.3, m.bodies());
  }
}

bool AmgPreconditioner::matches_hypre_assembly(const Eigen::SparseMatrix<double>& K) const {
  const Impl& m = *impl_;
  if (!m.A || K.rows() != m.n) return false;
  const Eigen::Index n = m.n;
  CsrMatrix A0;
  m.in_hypre_order(K, A0);
  std::vector<HYPRE_Int> row_sizes(static_cast<size_t>(n)), offd(static_cast<size_t>(n), 0);
  for (Eigen::Index r = 0; r < n; ++r) row_sizes[size_t(r)] = A0.outer[size_t(r) + 1] - A0.outer[size_t(r)];
  HYPRE_IJMatrix ij = nullptr;
  check(HYPRE_IJMatrixCreate(MPI_COMM_SELF, 0, HYPRE_BigInt(n - 1), 0, HYPRE_BigInt(n - 1), &ij), "matrix creation");
  HYPRE_IJMatrixSetObjectType(ij, HYPRE_PARCSR);
  HYPRE_IJMatrixSetDiagOffdSizes(ij, row_sizes.data(), offd.data());
  HYPRE_IJMatrixInitialize(ij);
  check(HYPRE_IJMatrixSetValues(ij, HYPRE_Int(n), row_sizes.data(), m.index.data(), A0.inner.data(),
                                A0.value.data()),
        "matrix assembly");
  check(HYPRE_IJMatrixAssemble(ij), "matrix assembly");
  hypre_ParCSRMatrix* assembled = nullptr;
  HYPRE_IJMatrixGetObject(ij, reinterpret_cast<void**>(&assembled));
  const hypre_CSRMatrix *a = hypre_ParCSRMatrixDiag(assembled), *ours = hypre_ParCSRMatrixDiag(m.A);
  const size_t nnz = size_t(K.nonZeros());
  // The values compared as bits (memcmp): the same hierarchy to the bit needs the same bits.
  const bool same = hypre_CSRMatrixNumRows(a) == hypre_CSRMatrixNumRows(ours) &&
                    hypre_CSRMatrixNumNonzeros(a) == hypre_CSRMatrixNumNonzeros(ours) &&
                    hypre_CSRMatrixNumNonzeros(hypre_ParCSRMatrixOffd(m.A)) == 0 &&
                    std::equal(hypre_CSRMatrixI(a), hypre_CSRMatrixI(a) + n + 1, hypre_CSRMatrixI(ours)) &&
                    std::equal(hypre_CSRMatrixJ(a), hypre_CSRMatrixJ(a) + nnz, hypre_CSRMatrixJ(ours)) &&
                    std::memcmp(hypre_CSRMatrixData(a), hypre_CSRMatrixData(ours), nnz * sizeof(double)) == 0;
  HYPRE_IJMatrixDestroy(ij);
  return same;
}

bool AmgPreconditioner::refresh(const Eigen::SparseMatrix<double>& K) {
  Impl& m = *impl_;
  if (!m.ours || K.rows() != m.n) return false;
  auto* data = reinterpret_cast<hypre_ParAMGData*>(m.amg);
  const std::vector<ChebyshevVCycle::CsrView> P = interpolations(data);
  if (m.transposed.empty())
    for (const auto& p : P) m.transposed.push_back(transpose(p));
  if (m.A) {
    // The set-up's K in hypre's matrix (ours: hypre's destroy frees the levels below it only), which a refreshed
    // hierarchy does not use, freed before the new K's copy is made, so that the two are never held at once.
    hypre_ParAMGDataAArray(data)[0] = nullptr;
    hypre_ParCSRMatrixDestroy(m.A), m.A = nullptr;
  }
  // K in hypre's numbering, written over the last refresh's copy (its buffers reused: fresh ones for 40 million
  // entries cost their pages' first faults at every refresh).
  m.refreshed.resize(P.size() + 1);
  m.in_hypre_order(K, m.refreshed[0]);
  for (size_t l = 0; l < P.size(); ++l)
    m.refreshed[l + 1] = galerkin_product(m.refreshed[l].ref(), P[l], m.transposed[l].ref());
  std::vector<ChebyshevVCycle::CsrView> A;
  for (const CsrMatrix& a : m.refreshed) A.push_back(a.ref());
  m.ours->setup(A, P, 2, 0.3, m.bodies());
  return true;
}

void AmgPreconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const {
  const Impl& m = *impl_;
  if (!m.amg || r.size() != m.n) throw Error("multigrid preconditioner applied before its set-up");
  // Into hypre's numbering (body_order.hpp), one cycle, and back.
  m.in.resize(m.n), m.out.resize(m.n);
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < m.n; ++i) m.in[i] = r[m.unknown[size_t(i)]];
  if (m.ours) {
    m.ours->apply(m.in, m.out);
  } else {
    // The cycle starts from zero: it is then a fixed linear operator, as conjugate gradients require.
    HYPRE_ParVectorSetConstantValues(m.x, 0.0);
    check(HYPRE_IJVectorSetValues(m.b_ij, HYPRE_Int(m.n), m.index.data(), m.in.data()), "multigrid right-hand side");
    check(HYPRE_BoomerAMGSolve(m.amg, m.A, m.b, m.x), "multigrid cycle");
    check(HYPRE_IJVectorGetValues(m.x_ij, HYPRE_Int(m.n), m.index.data(), m.out.data()), "multigrid result");
  }
  z.resize(m.n);
#pragma omp parallel for schedule(static)
  for (Eigen::Index i = 0; i < m.n; ++i) z[m.unknown[size_t(i)]] = m.out[i];
}

#else  // built without hypre

struct AmgPreconditioner::Impl {};
bool AmgPreconditioner::available() { return false; }
AmgPreconditioner::AmgPreconditioner() { throw Error("this build has no multigrid preconditioner (hypre)"); }
AmgPreconditioner::~AmgPreconditioner() = default;
bool AmgPreconditioner::ready() const { return false; }
Eigen::Index AmgPreconditioner::rows() const { return 0; }
void AmgPreconditioner::setup(const Eigen::SparseMatrix<double>&, Eigen::Index, AmgSmoother) {}
bool AmgPreconditioner::refresh(const Eigen::SparseMatrix<double>&) { return false; }
bool AmgPreconditioner::matches_hypre_assembly(const Eigen::SparseMatrix<double>&) const { return false; }
void AmgPreconditioner::apply(const Eigen::VectorXd&, Eigen::VectorXd&) const {}

#endif

}  // namespace creepdem
