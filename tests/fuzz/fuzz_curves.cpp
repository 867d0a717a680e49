// libFuzzer harness (b): the curve-CSV reader, creepdem::read_curves, and the write/read round trip. See
// fuzz_targets.hpp for the contract; a creepdem::fuzz::Finding or any exception other than creepdem::Error
// escapes from here and libFuzzer saves the input as a crash.
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  creepdem::fuzz::check_curves_input(data, size);
  return 0;
}
