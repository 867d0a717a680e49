// `creepdem plugins [--json]`: every plugin found, with its parameters (unit, default, range).
#include <creepdem/plugin_loader.hpp>
#include <fmt/format.h>

#include <cmath>

#include "commands.hpp"

namespace creepdem::cli {

namespace {
std::string json_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) o += fmt::format("\\u{:04x}", int(c));
        else o += c;
    }
  }
  return o;
}
std::string json_number(double v) {
  if (std::isinf(v)) return v > 0 ? "\"inf\"" : "\"-inf\"";
  if (std::isnan(v)) return "null";
  return fmt::format("{}", v);
}
const char* kind_name(int k) { return k == CREEPDEM_KIND_CONTACT ? "contact" : k == CREEPDEM_KIND_STAGE ? "stage" : "?"; }
std::string range_text(const creepdem_param_spec& s) {
  auto f = [](double v) { return std::isinf(v) ? std::string(v > 0 ? "inf" : "-inf") : fmt::format("{:g}", v); };
  return fmt::format("[{}, {}]", f(s.min_value), f(s.max_value));
}
}  // namespace

std::function<int()> add_plugins_command(CLI::App& app, const Common& common) {
  auto* sub = app.add_subcommand("plugins", "list the contact and stage plugins found, with their parameters");
  auto json = std::make_shared<bool>(false);
  sub->add_flag("--json", *json, "print JSON instead of text");
  return [json, &common]() {
    PluginRegistry reg(common.plugin_dirs());
    if (*json) {
      fmt::print("{{\"plugins\": [");
      bool first = true;
      for (const auto& p : reg.plugins()) {
        const auto& i = p.info();
        fmt::print("{}\n  {{\"kind\": \"{}\", \"name\": \"{}\", \"version\": \"{}\", \"abi\": \"{}.{}\", "
                   "\"summary\": \"{}\", \"file\": \"{}\", \"parameters\": [",
                   first ? "" : ",", kind_name(i.kind), json_escape(i.name), json_escape(i.version), i.abi_major,
                   i.abi_minor, json_escape(i.summary ? i.summary : ""), json_escape(p.file().string()));
        first = false;
        for (int k = 0; k < i.param_count; ++k) {
          const auto& s = i.params[k];
          if (s.type == CREEPDEM_PARAM_TEXT)
            fmt::print("{}\n    {{\"name\": \"{}\", \"type\": \"text\", \"default\": {}, \"required\": {}, "
                       "\"doc\": \"{}\"}}",
                       k ? "," : "", json_escape(s.name),
                       s.default_text ? "\"" + json_escape(s.default_text) + "\"" : "null",
                       s.required ? "true" : "false", json_escape(s.doc ? s.doc : ""));
          else
            fmt::print("{}\n    {{\"name\": \"{}\", \"type\": \"number\", \"unit\": \"{}\", \"default\": {}, "
                       "\"min\": {}, \"max\": {}, \"required\": {}, \"doc\": \"{}\"}}",
                       k ? "," : "", json_escape(s.name), json_escape(s.unit ? s.unit : ""),
                       s.required ? "null" : json_number(s.default_value), json_number(s.min_value),
                       json_number(s.max_value), s.required ? "true" : "false", json_escape(s.doc ? s.doc : ""));
        }
        fmt::print("]}}");
      }
      fmt::print("\n], \"problems\": [");
      for (size_t k = 0; k < reg.problems().size(); ++k)
        fmt::print("{}\"{}\"", k ? ", " : "", json_escape(reg.problems()[k]));
      fmt::print("]}}\n");
      return 0;
    }
    if (reg.plugins().empty()) fmt::print("no plugins found\n");
    for (const auto& p : reg.plugins()) {
      const auto& i = p.info();
      fmt::print("{} {} {} (ABI {}.{})  {}\n  {}\n", kind_name(i.kind), i.name, i.version, i.abi_major, i.abi_minor,
                 p.file().string(), i.summary ? i.summary : "");
      for (int k = 0; k < i.param_count; ++k) {
        const auto& s = i.params[k];
        if (s.type == CREEPDEM_PARAM_TEXT)
          fmt::print("    {:<18} text     default {:<12} {}\n", s.name,
                     s.default_text ? fmt::format("'{}'", s.default_text) : "(required)", s.doc ? s.doc : "");
        else
          fmt::print("    {:<18} {:<8} default {:<12} range {:<22} {}\n", s.name, s.unit ? s.unit : "",
                     s.required ? "(required)" : fmt::format("{:g}", s.default_value), range_text(s),
                     s.doc ? s.doc : "");
      }
    }
    for (const auto& e : reg.problems()) fmt::print(stderr, "warning: {}\n", e);
    return 0;
  };
}

}  // namespace creepdem::cli
