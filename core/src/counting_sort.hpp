// A stable counting sort by integer key, as compressed rows: the broad phase's cells (neighbor.cpp), the
// quasi-static stiffness assembly's contacts by body (stiffness_assembly.cpp) and the force loop's particles by
// thread (forces.cpp, split_sums) group items by key with it.
#pragma once
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

namespace creepdem {

// keys[i] in [0, nkeys). On return start has nkeys + 1 offsets and order[start[k] .. start[k + 1]) are the items
// of key k in increasing index order (stable), so a key's items keep the order of the input.
template <class Offset, class Key, class Index>
void counting_sort(const std::vector<Key>& keys, size_t nkeys, std::vector<Offset>& start, std::vector<Index>& order) {
  start.assign(nkeys + 1, Offset(0));
  for (const Key k : keys) ++start[size_t(k) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  order.resize(keys.size());
  std::vector<Offset> fill(start.begin(), start.end() - 1);
  for (size_t i = 0; i < keys.size(); ++i) order[size_t(fill[size_t(keys[i])]++)] = Index(i);
}

}  // namespace creepdem
