// Header-only helper for stage plugins: write a stage as a C++ struct with a run(StageContext&) that may
// throw; get the C entry point for free.
//
//   struct MyStage {
//     static constexpr const char* name = "my_stage";
//     static constexpr const char* version = "1.0.0";
//     static constexpr const char* summary = "what it does";
//     static constexpr const char* reads = "particles";    // state it needs (comma-separated)
//     static constexpr const char* writes = "air_voids";   // state it provides
//     static constexpr creepdem_param_spec params[] = { creepdem::number_param("target", "1", 0.04, 0, 0.5, "...") };
//     static void run(creepdem::StageContext& ctx);
//   };
//   CREEPDEM_STAGE_PLUGIN(MyStage)
#ifndef CREEPDEM_STAGE_HELPER_HPP
#define CREEPDEM_STAGE_HELPER_HPP

#include <creepdem/plugin_helper.hpp>
#include <creepdem/stage_abi.h>

#include <array>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

// Whether the host's table has entry `member` (a function pointer) and fills it: a host built before that
// entry was added ends its table earlier (its struct_size says where). Check before calling any entry newer
// than ABI 1.0, e.g. `if (CREEPDEM_HOST_HAS(api, stop_clumps)) api->stop_clumps(h);`.
#define CREEPDEM_HOST_HAS(api, member) \
  ((api)->struct_size >= offsetof(creepdem_host_api, member) + sizeof((api)->member) && (api)->member != nullptr)

namespace creepdem {

// Thrown by StageContext when the host refuses a call; becomes the stage's error message.
struct StageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class StageContext {
 public:
  StageContext(const creepdem_plugin_info* info, const double* numbers, const char* const* texts,
               const creepdem_host_api* host, void* h)
      : api(host), h(h), info_(info), numbers_(numbers), texts_(texts) {}

  double number(const char* key) const { return numbers_[index(key)]; }
  std::string text(const char* key) const { return texts_[index(key)] ? texts_[index(key)] : ""; }

  // Throws StageError with the host's message when `status` is non-zero.
  void check(int status, const char* what) const {
    if (status != 0) throw StageError(std::string(what) + ": " + api->last_error(h));
  }
  void log(const std::string& s) const { api->log(h, s.c_str()); }
  void progress(double f, const std::string& what) const { api->progress(h, f, what.c_str()); }
  double uniform() const { return api->random_uniform(h); }

  void set_array(const std::string& key, const std::vector<double>& v) const {
    check(api->set_array(h, key.c_str(), v.data(), v.size()), "set_array");
  }
  // Throws when absent (the runner's chain check should have made that impossible).
  std::vector<double> array(const std::string& key) const {
    size_t n = 0;
    const double* p = api->get_array(h, key.c_str(), &n);
    if (!p) throw StageError("no value '" + key + "' on the blackboard (which stage provides it?)");
    return std::vector<double>(p, p + n);
  }
  bool has_array(const std::string& key) const {
    size_t n = 0;
    return api->get_array(h, key.c_str(), &n) != nullptr;
  }
  void set_result(const std::string& key, double v) const { check(api->set_result(h, key.c_str(), v), "set_result"); }
  void set_result_text(const std::string& key, const std::string& v) const {
    check(api->set_result_text(h, key.c_str(), v.c_str()), "set_result_text");
  }
  // Runs n steps; throws on a numerical fault or an interrupt.
  void run_steps(uint64_t n) const { check(api->run_steps(h, n), "run_steps"); }
  int add_contact_model(const std::string& plugin, const std::vector<std::pair<std::string, double>>& kv) const {
    std::vector<const char*> keys;
    std::vector<double> vals;
    for (const auto& [k, v] : kv) keys.push_back(k.c_str()), vals.push_back(v);
    const int m = api->add_contact_model(h, plugin.c_str(), kv.size(), keys.data(), vals.data());
    if (m < 0) throw StageError("contact model '" + plugin + "': " + api->last_error(h));
    return m;
  }

  const creepdem_host_api* api;
  void* h;

 private:
  int index(const char* key) const {
    for (int p = 0; p < info_->param_count; ++p)
      if (std::strcmp(info_->params[p].name, key) == 0) return p;
    throw StageError(std::string("stage '") + info_->name + "' has no parameter '" + key + "' (plugin bug)");
  }
  const creepdem_plugin_info* info_;
  const double* numbers_;
  const char* const* texts_;
};

namespace detail {
template <class Stage> struct StageThunks {
  static const creepdem_plugin_info* info();
  static int run(const double* numbers, const char* const* texts, const creepdem_host_api* host, void* h, char* err,
                 size_t len) {
    try {
      StageContext ctx(info(), numbers, texts, host, h);
      Stage::run(ctx);
      return 0;
    } catch (const std::exception& e) {
      write_error(err, len, e.what());
    } catch (...) {
      write_error(err, len, "unknown exception");
    }
    return 1;
  }
};
template <class Stage> const creepdem_plugin_info* StageThunks<Stage>::info() {
  static const creepdem_stage_vtable vt{Stage::reads, Stage::writes, &StageThunks<Stage>::run};
  static const creepdem_plugin_info pi = [] {
    creepdem_plugin_info i{};
    i.abi_major = CREEPDEM_ABI_MAJOR;
    i.abi_minor = CREEPDEM_ABI_MINOR;
    i.struct_size = sizeof(creepdem_plugin_info);
    i.kind = CREEPDEM_KIND_STAGE;
    i.name = Stage::name;
    i.version = Stage::version;
    i.summary = Stage::summary;
    i.param_count = static_cast<int>(std::size(Stage::params));
    i.params = Stage::params;
    i.contact = nullptr;
    i.stage = &vt;
    return i;
  }();
  return &pi;
}
}  // namespace detail
}  // namespace creepdem

#define CREEPDEM_STAGE_PLUGIN(Stage)                                                   \
  extern "C" CREEPDEM_EXPORT const creepdem_plugin_info* creepdem_plugin_entry(void) { \
    return ::creepdem::detail::StageThunks<Stage>::info();                             \
  }

#endif  // CREEPDEM_STAGE_HELPER_HPP
