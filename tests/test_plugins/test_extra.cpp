// A good contact plugin that lives outside the real plugin folder: test_plugin_loader finds it only
// through --plugin-path or CREEPDEM_PLUGIN_PATH. A plain linear spring, nothing more.
#include <creepdem/plugin_helper.hpp>

namespace {

struct TestExtra {
  static constexpr const char* name = "test_extra";
  static constexpr const char* version = "0.1.0";
  static constexpr const char* summary = "test plugin: a normal spring found through an extra plugin folder";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("stiffness", "N/m", 1e4, 0.0, 1e12, "normal stiffness"),
  };
  static void stiffness(const double* p, double& kn, double& ks) { kn = p[0], ks = 0; }
  static void compute(const double* p, const creepdem_contact_input& in, double*, creepdem_contact_output& out) {
    out.normal_force = in.overlap > 0 ? p[0] * in.overlap : 0.0;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(TestExtra)
