// Test stage: writes "thing"; makes a few spheres and a curve from its parameters and the random stream.
#include <creepdem/stage_helper.hpp>

namespace {
struct FixtureSource {
  static constexpr const char* name = "fixture_source";
  static constexpr const char* version = "0.0.1";
  static constexpr const char* summary = "test fixture: writes 'thing'";
  static constexpr const char* reads = "";
  static constexpr const char* writes = "thing";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("stress", "Pa", 6e5, 1.0, 1e9, "a stress"),
      creepdem::number_param("length", "m", 1e-3, 1e-6, 1.0, "a length"),
      creepdem::number_param("count", "1", 3, 1, 100, "how many spheres"),
      creepdem::text_param("label", "simulated", "curve name"),
  };
  static void run(creepdem::StageContext& ctx) {
    const int n = int(ctx.number("count"));
    for (int k = 0; k < n; ++k) {
      const double x[3] = {ctx.uniform(), ctx.uniform(), ctx.uniform()};
      if (ctx.api->add_sphere(ctx.h, x, ctx.number("length"), 2000, 1, -1) < 0) ctx.check(1, "add_sphere");
    }
    ctx.set_array("thing", {ctx.number("stress"), ctx.number("length")});
    for (int k = 0; k < 5; ++k)
      ctx.check(ctx.api->add_curve_row(ctx.h, ctx.text("label").c_str(), k, ctx.number("stress") / 1e6,
                                       ctx.api->temperature_c(ctx.h), 1e-4 * k * ctx.uniform()),
                "add_curve_row");
    ctx.set_result("stress_pa", ctx.number("stress"));
  }
};
}  // namespace
CREEPDEM_STAGE_PLUGIN(FixtureSource)
