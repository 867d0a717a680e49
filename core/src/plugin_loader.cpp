#include <creepdem/errors.hpp>
#include <creepdem/plugin_loader.hpp>
#include <fmt/format.h>

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace creepdem {
namespace fs = std::filesystem;

LoadedPlugin::LoadedPlugin(fs::path file, std::shared_ptr<void> handle, const creepdem_plugin_info* info)
    : file_(std::move(file)), handle_(std::move(handle)), info_(info) {}

int LoadedPlugin::history_size() const {
  if (!info_->contact) return 0;
  int n = 0;
  for (int s = 0; s < info_->contact->history_slot_count; ++s)
    n += info_->contact->history_slots[s].kind == CREEPDEM_HISTORY_TANGENT_VECTOR ? 3 : 1;
  return n;
}

static std::string check_schema(const creepdem_plugin_info* info) {
  for (int p = 0; p < info->param_count; ++p) {
    const auto& s = info->params[p];
    if (!s.name || !*s.name) return fmt::format("parameter #{} has no name", p);
    if (s.type == CREEPDEM_PARAM_NUMBER && !(s.min_value <= s.max_value))
      return fmt::format("parameter '{}' has min {} > max {}", s.name, s.min_value, s.max_value);
    if (s.type == CREEPDEM_PARAM_NUMBER && !s.required &&
        !(s.default_value >= s.min_value && s.default_value <= s.max_value))
      return fmt::format("parameter '{}' has default {} outside [{}, {}]", s.name, s.default_value, s.min_value,
                         s.max_value);
  }
  if (info->kind == CREEPDEM_KIND_CONTACT) {
    const auto* c = info->contact;
    if (!c) return "contact plugin without a contact table";
    std::string missing;
    if (!c->compute) missing += " compute";
    if (!c->stiffness) missing += " stiffness";
    if (!c->init_history) missing += " init_history";
    if (!c->check_params) missing += " check_params";
    if (!missing.empty()) return "contact table lacks required function(s):" + missing;
  } else if (info->kind == CREEPDEM_KIND_STAGE) {
    if (!info->stage || !info->stage->run) return "stage plugin without a run function";
  } else {
    return fmt::format("unknown plugin kind {}", info->kind);
  }
  return {};
}

LoadedPlugin load_plugin_file(const fs::path& file) {
  void* raw = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!raw) {
    const char* why = dlerror();
    throw Error(fmt::format("plugin {}: cannot be opened: {}", file.string(), why ? why : "unknown reason"));
  }
  std::shared_ptr<void> handle(raw, [](void* h) { dlclose(h); });
  dlerror();
  void* sym = dlsym(raw, CREEPDEM_PLUGIN_ENTRY_SYMBOL);
  if (!sym)
    throw Error(fmt::format("plugin {}: entry point '{}' is missing (is it a creepdem plugin?)", file.string(),
                            CREEPDEM_PLUGIN_ENTRY_SYMBOL));
  auto entry = reinterpret_cast<creepdem_plugin_entry_fn>(sym);
  const creepdem_plugin_info* info = entry();
  if (!info) throw Error(fmt::format("plugin {}: '{}' returned no plugin info", file.string(), CREEPDEM_PLUGIN_ENTRY_SYMBOL));
  // Every ABI refusal names the file, the entry point and both versions: that is what the user needs to
  // find the library and to know which side to rebuild.
  if (info->abi_major != CREEPDEM_ABI_MAJOR)
    throw Error(fmt::format("plugin {}: '{}' reports ABI {}.{}, but this creepdem has ABI {}.{} and needs the "
                            "same major version; rebuild the plugin against this creepdem",
                            file.string(), CREEPDEM_PLUGIN_ENTRY_SYMBOL, info->abi_major, info->abi_minor,
                            CREEPDEM_ABI_MAJOR, CREEPDEM_ABI_MINOR));
  if (info->abi_minor > CREEPDEM_ABI_MINOR)
    throw Error(fmt::format("plugin {}: '{}' reports ABI {}.{}, newer than this creepdem's ABI {}.{}; update "
                            "creepdem or rebuild the plugin against this one",
                            file.string(), CREEPDEM_PLUGIN_ENTRY_SYMBOL, info->abi_major, info->abi_minor,
                            CREEPDEM_ABI_MAJOR, CREEPDEM_ABI_MINOR));
  if (info->struct_size < sizeof(creepdem_plugin_info))
    throw Error(fmt::format("plugin {}: '{}' returned a {}-byte plugin info (ABI {}.{}), but this creepdem "
                            "(ABI {}.{}) needs at least {} bytes; rebuild the plugin against this creepdem",
                            file.string(), CREEPDEM_PLUGIN_ENTRY_SYMBOL, info->struct_size, info->abi_major,
                            info->abi_minor, CREEPDEM_ABI_MAJOR, CREEPDEM_ABI_MINOR, sizeof(creepdem_plugin_info)));
  if (!info->name || !*info->name) throw Error(fmt::format("plugin {}: has no name", file.string()));
  if (auto bad = check_schema(info); !bad.empty())
    throw Error(fmt::format("plugin {} ('{}'): {}", file.string(), info->name, bad));
  return LoadedPlugin(file, std::move(handle), info);
}

static fs::path executable_dir() {
  std::error_code ec;
  auto exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

std::vector<fs::path> default_plugin_dirs(const std::vector<fs::path>& extra) {
  std::vector<fs::path> dirs;
  auto exe = executable_dir();
  dirs.push_back(exe.parent_path() / "plugins");                  // build tree: <build>/bin -> <build>/plugins
  dirs.push_back(exe.parent_path() / "lib" / "creepdem" / "plugins");  // installed: <prefix>/bin
  if (const char* env = std::getenv("CREEPDEM_PLUGIN_PATH")) {
    std::string s = env;
    size_t start = 0;
    while (start <= s.size()) {
      size_t colon = s.find(':', start);
      std::string part = s.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      if (!part.empty()) dirs.emplace_back(part);
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
  }
  for (const auto& e : extra) dirs.push_back(e);
  return dirs;
}

PluginRegistry::PluginRegistry(const std::vector<fs::path>& dirs) {
  for (const auto& dir : dirs) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) continue;
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
      const auto name = entry.path().filename().string();
      if (entry.is_regular_file() && name.rfind("libcreepdem_", 0) == 0 && entry.path().extension() == ".so")
        files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      try {
        auto p = load_plugin_file(f);
        if (find(p.name())) continue;  // first folder wins: build tree before user folders
        plugins_.push_back(std::move(p));
      } catch (const Error& e) {
        problems_.push_back(e.what());
      }
    }
  }
}

const LoadedPlugin* PluginRegistry::find(const std::string& name) const {
  for (const auto& p : plugins_)
    if (p.name() == name) return &p;
  return nullptr;
}

const LoadedPlugin& PluginRegistry::get(const std::string& name, int kind) const {
  const char* kind_name = kind == CREEPDEM_KIND_CONTACT ? "contact" : "stage";
  const LoadedPlugin* p = find(name);
  if (p && p->info().kind == kind) return *p;
  std::vector<std::string> names;
  for (const auto& q : plugins_)
    if (q.info().kind == kind) names.push_back(q.name());
  std::string hint = nearest_name(name, names);
  std::string msg = p ? fmt::format("plugin '{}' is not a {} plugin", name, kind_name)
                      : fmt::format("no {} plugin named '{}'", kind_name, name);
  // A library of that name that was found but refused is the likelier story than a typo: say why.
  if (!p)
    for (const auto& problem : problems_)
      if (problem.find("libcreepdem_" + name + ".so") != std::string::npos) {
        msg += fmt::format(" that loads: {}", problem);
        throw Error(msg);
      }
  if (!hint.empty()) msg += fmt::format(" (did you mean '{}'?)", hint);
  std::string all;
  for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
  msg += fmt::format("; known {} plugins: {}", kind_name, all.empty() ? "none" : all);
  throw Error(msg);
}

int param_index(const creepdem_plugin_info& info, const std::string& name) {
  for (int p = 0; p < info.param_count; ++p)
    if (name == info.params[p].name) return p;
  return -1;
}

std::string nearest_name(const std::string& word, const std::vector<std::string>& candidates) {
  auto distance = [](const std::string& a, const std::string& b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (size_t j = 1; j <= b.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      std::swap(prev, cur);
    }
    return prev[b.size()];
  };
  std::string best;
  size_t best_d = std::max<size_t>(3, word.size() / 2) + 1;
  for (const auto& c : candidates) {
    size_t d = distance(word, c);
    if (d < best_d) best_d = d, best = c;
  }
  return best;
}

ResolvedParams resolve_params(const creepdem_plugin_info& info, const ParamMap& given, const std::string& where) {
  std::vector<std::string> names;
  for (int p = 0; p < info.param_count; ++p) names.emplace_back(info.params[p].name);
  for (const auto& [key, value] : given) {
    if (param_index(info, key) < 0) {
      std::string hint = nearest_name(key, names);
      std::string all;
      for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
      throw Error(fmt::format("{}: unknown parameter '{}' for plugin '{}'{}; expected one of: {}", where, key,
                              info.name, hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint),
                              all.empty() ? "(none)" : all));
    }
  }
  ResolvedParams out;
  out.numbers.assign(info.param_count, 0.0);
  out.texts.assign(info.param_count, std::string());
  for (int p = 0; p < info.param_count; ++p) {
    const auto& spec = info.params[p];
    auto it = given.find(spec.name);
    if (spec.type == CREEPDEM_PARAM_TEXT) {
      if (it != given.end()) {
        if (!it->second.text)
          throw Error(fmt::format("{}: parameter '{}' of plugin '{}' must be text", where, spec.name, info.name));
        out.texts[p] = *it->second.text;
      } else if (spec.required || !spec.default_text) {
        throw Error(fmt::format("{}: missing required parameter '{}' of plugin '{}' ({})", where, spec.name,
                                info.name, spec.doc ? spec.doc : ""));
      } else {
        out.texts[p] = spec.default_text;
      }
      continue;
    }
    double v;
    if (it != given.end()) {
      if (!it->second.number)
        throw Error(fmt::format("{}: parameter '{}' of plugin '{}' must be a number in {}, got '{}'", where,
                                spec.name, info.name, spec.unit, it->second.text.value_or("")));
      v = *it->second.number;
    } else if (spec.required) {
      throw Error(fmt::format("{}: missing required parameter '{}' of plugin '{}' ({}, in {})", where, spec.name,
                              info.name, spec.doc ? spec.doc : "", spec.unit));
    } else {
      v = spec.default_value;
    }
    if (std::isnan(v) || (std::isinf(v) && !std::isinf(spec.max_value)))
      throw Error(fmt::format("{}: parameter '{}' of plugin '{}' is {}; expected a finite number in {}", where,
                              spec.name, info.name, v, spec.unit));
    if (v < spec.min_value || v > spec.max_value)
      throw Error(fmt::format("{}: parameter '{}' of plugin '{}' = {} {} is out of range [{}, {}]", where,
                              spec.name, info.name, v, spec.unit, spec.min_value, spec.max_value));
    out.numbers[p] = v;
  }
  if (info.kind == CREEPDEM_KIND_CONTACT) {
    char err[512] = {0};
    if (info.contact->check_params(out.numbers.data(), err, sizeof err) != 0)
      throw Error(fmt::format("{}: parameters of plugin '{}' rejected: {}", where, info.name, err));
  }
  return out;
}

}  // namespace creepdem
