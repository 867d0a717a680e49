// A numbering of the quasi-static stiffness matrix's bodies that keeps contacting bodies close in memory, for
// the multigrid solver (amg_preconditioner.cpp).
//
// Why: the bodies come in the order the specimen was built (the mortar spheres at random places), so a row of K
// couples unknowns anywhere in the vector, and hypre's smoother, which sweeps the rows in order, reads its
// iterate all over memory (6 MB at full fidelity, beyond the core's caches). Numbered by reverse Cuthill-McKee
// (breadth-first levels of the contact graph), a row's neighbours lie within a few levels of it. On a K of the
// full-fidelity creep_validation specimen (723,679 unknowns, 40.6 million entries; one core, to 1e-3 from zero,
// l1-Gauss-Seidel, 2026-12-23): set-up 1.45 s against 1.69-1.73 s, 69 iterations of 0.28 s against 81 of 0.29 s
// (bench/README.md "Creep time to solution").
//
// Internal to the engine (core/src), header-only so that a test can check it.
#pragma once
#include <algorithm>
#include <cstdint>
#include <vector>

namespace creepdem {

// K's sparsity pattern as compressed columns (or rows: it is symmetric) of n unknowns: the first n - walls come
// six per body, the last `walls` one per loaded wall. Returns, for each new position, the old unknown it takes:
// the bodies in reverse Cuthill-McKee order of the graph of the bodies that share an entry of K (a body's six
// unknowns stay together and in order), the walls last in their own order. Each connected part of the graph is
// numbered from its lowest-numbered body, so the order depends on the pattern only.
inline std::vector<int> reverse_cuthill_mckee_unknowns(const int* outer, const int* inner, int64_t n, int64_t walls) {
  const int64_t bodies = (n - walls) / 6;
  std::vector<int> degree(static_cast<size_t>(bodies));
  for (int64_t b = 0; b < bodies; ++b) degree[size_t(b)] = outer[6 * b + 1] - outer[6 * b];
  std::vector<int> order;
  order.reserve(size_t(bodies));
  std::vector<char> seen(static_cast<size_t>(bodies), 0);
  for (int64_t start = 0; start < bodies; ++start) {
    if (seen[size_t(start)]) continue;
    size_t head = order.size();
    order.push_back(int(start));
    seen[size_t(start)] = 1;
    while (head < order.size()) {
      const int b = order[head++];
      const size_t first = order.size();
      // A body's neighbours are the bodies of the translation columns of its first row (a contact couples all
      // six unknowns of both bodies, so one row of the six lists them all).
      for (int k = outer[6 * b]; k < outer[6 * b + 1]; ++k) {
        const int c = inner[k];
        if (c >= 6 * bodies || c % 6 != 0) continue;
        if (!seen[size_t(c / 6)]) seen[size_t(c / 6)] = 1, order.push_back(c / 6);
      }
      std::stable_sort(order.begin() + std::ptrdiff_t(first), order.end(),
                       [&](int a, int c) { return degree[size_t(a)] < degree[size_t(c)]; });
    }
  }
  std::reverse(order.begin(), order.end());
  std::vector<int> unknowns(static_cast<size_t>(n));
  for (int64_t p = 0; p < bodies; ++p)
    for (int c = 0; c < 6; ++c) unknowns[size_t(6 * p + c)] = 6 * order[size_t(p)] + c;
  for (int64_t d = 6 * bodies; d < n; ++d) unknowns[size_t(d)] = int(d);
  return unknowns;
}

}  // namespace creepdem
