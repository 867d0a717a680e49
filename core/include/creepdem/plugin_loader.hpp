// Finds, opens and checks plugin libraries; turns a user's parameter map into a validated array.
#pragma once
#include <creepdem/plugin_abi.h>

#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace creepdem {

// A plugin library that passed every ABI check. Closing happens when the last copy goes away.
class LoadedPlugin {
 public:
  LoadedPlugin(std::filesystem::path file, std::shared_ptr<void> handle, const creepdem_plugin_info* info);
  const creepdem_plugin_info& info() const { return *info_; }
  const std::filesystem::path& file() const { return file_; }
  std::string name() const { return info_->name; }
  bool is_contact() const { return info_->kind == CREEPDEM_KIND_CONTACT; }
  bool is_stage() const { return info_->kind == CREEPDEM_KIND_STAGE; }
  int history_size() const;  // doubles of per-contact history (contact plugins)

 private:
  std::filesystem::path file_;
  std::shared_ptr<void> handle_;
  const creepdem_plugin_info* info_;
};

// Opens one library and checks it; throws creepdem::Error naming the file, the symbol and the versions.
LoadedPlugin load_plugin_file(const std::filesystem::path& file);

// The folders searched for plugins: <exe dir>/../plugins, then CREEPDEM_PLUGIN_PATH (':'-separated),
// then any extra folders given on the command line.
std::vector<std::filesystem::path> default_plugin_dirs(const std::vector<std::filesystem::path>& extra = {});

// All plugins found in `dirs` (libraries named libcreepdem_*.so). Libraries that fail to load are
// reported in `problems` rather than aborting the scan.
class PluginRegistry {
 public:
  explicit PluginRegistry(const std::vector<std::filesystem::path>& dirs);
  const std::vector<LoadedPlugin>& plugins() const { return plugins_; }
  const std::vector<std::string>& problems() const { return problems_; }
  // Throws creepdem::Error when missing, suggesting the nearest name.
  const LoadedPlugin& get(const std::string& name, int kind) const;
  const LoadedPlugin* find(const std::string& name) const;

 private:
  std::vector<LoadedPlugin> plugins_;
  std::vector<std::string> problems_;
};

// Parameter values as the user gave them (numbers or text), keyed by name.
struct ParamValue {
  std::optional<double> number;
  std::optional<std::string> text;
};
using ParamMap = std::map<std::string, ParamValue>;

// Validated parameters in schema order. `where` prefixes every error (e.g. "pipeline.yaml:12: stage 'loading'").
struct ResolvedParams {
  std::vector<double> numbers;
  std::vector<std::string> texts;
};
ResolvedParams resolve_params(const creepdem_plugin_info& info, const ParamMap& given, const std::string& where);

// Index of a parameter by name in a plugin's schema, or -1.
int param_index(const creepdem_plugin_info& info, const std::string& name);

// Levenshtein-nearest candidate, for "did you mean" hints ("" when nothing is close).
std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace creepdem
