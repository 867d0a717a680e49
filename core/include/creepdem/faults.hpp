// Numerical fault detection: a run that blows up stops with a clear message (what, at which step, which
// particle or contact) instead of writing silent nonsense. Checked every few steps, not in the hot loop.
#pragma once
#include <creepdem/world.hpp>

#include <optional>
#include <string>

namespace creepdem {

struct FaultLimits {
  double max_overlap_fraction = 0.5;  // overlap / mean radius of the pair beyond which a contact is a fault
  double max_kinetic_jump = 1e6;      // kinetic energy growing by this factor between checks is a fault
  double kinetic_floor = 1e-30;       // J: below this the jump test is skipped (a system at rest)
  // A jump that leaves the kinetic energy below this fraction of the stored (elastic) energy is not a blow-up,
  // whose kinetic energy grows to the stored one's order: a mass-scaled specimen creeping almost at rest
  // (creep_validation quick, seated under 0.12 MPa, 8e-17 J) jumped 5e6-fold as a contact formed.
  double kinetic_stored_floor = 1e-3;
};

struct Fault {
  std::string what;     // one sentence for the user
  int64_t particle = -1;
  int64_t contact = -1;
};

class FaultMonitor {
 public:
  explicit FaultMonitor(FaultLimits limits = {}) : limits_(limits) {}
  // Returns the first fault found in `w` now, or nothing. Remembers the kinetic energy for the jump test.
  std::optional<Fault> check(const World& w);
  void reset() { last_kinetic_ = -1; }

 private:
  FaultLimits limits_;
  double last_kinetic_ = -1;
};

}  // namespace creepdem
