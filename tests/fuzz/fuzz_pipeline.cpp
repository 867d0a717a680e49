// libFuzzer harness (a): the pipeline reader, creepdem::load_pipeline. See fuzz_targets.hpp for the contract;
// an exception other than creepdem::Error escapes from here and libFuzzer saves the input as a crash.
#include <cstdio>
#include <cstdlib>

#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Without the fixtures every input stops at "no stage plugin named ...": the run would test nothing.
  const auto& reg = creepdem::fuzz::fuzz_registry();
  if (!reg.find("fixture_source") || !reg.find("fixture_sink")) {
    std::fprintf(stderr, "fuzz_pipeline: the stage fixtures are missing from %s\n", CREEPDEM_FIXTURE_DIR);
    std::abort();
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  creepdem::fuzz::check_pipeline_input(data, size);
  return 0;
}
