// Test stage: reads "thing" (so the chain check has something to check); can be told to fail.
#include <creepdem/stage_helper.hpp>

namespace {
struct FixtureSink {
  static constexpr const char* name = "fixture_sink";
  static constexpr const char* version = "0.0.1";
  static constexpr const char* summary = "test fixture: reads 'thing'";
  static constexpr const char* reads = "thing";
  static constexpr const char* writes = "";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("fail", "1", 0, 0, 1, "1: throw an error"),
  };
  static void run(creepdem::StageContext& ctx) {
    if (ctx.number("fail") != 0) throw creepdem::StageError("asked to fail");
    const auto v = ctx.array("thing");
    ctx.set_result("thing_sum", v[0] + v[1]);
  }
};
}  // namespace
CREEPDEM_STAGE_PLUGIN(FixtureSink)
