#include "html.hpp"

#include <cctype>
#include <sstream>
#include <string_view>

#include "templates.hpp"

namespace creepdem::report {

std::string esc(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

std::string url(const std::string& path) {
  static const char* hex = "0123456789ABCDEF";
  std::string o;
  for (unsigned char c : path) {
    if (std::isalnum(c) || std::string_view("-._~/=+,").find(char(c)) != std::string_view::npos) o += char(c);
    else o += '%', o += hex[c >> 4], o += hex[c & 15];
  }
  return o;
}

std::string paragraphs(const std::string& s, const std::string& css_class) {
  if (s.empty()) return "";
  const std::string open = css_class.empty() ? "<p>" : "<p class=\"" + css_class + "\">";
  std::string out, para, line;
  std::istringstream in(s);
  auto flush = [&] {
    if (!para.empty()) out += open + esc(para) + "</p>\n";
    para.clear();
  };
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) flush();
    else para += (para.empty() ? "" : " ") + line;
  }
  flush();
  return out;
}

namespace {
void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + to.size())) s.replace(p, from.size(), to);
}
}  // namespace

std::string page(const std::string& title, const std::string& nav, const std::string& body, const std::string& footer) {
  std::string s = page_skeleton();
  // Body last: it is the only part that could contain a placeholder-like text.
  replace_all(s, "{{title}}", esc(title));
  replace_all(s, "{{nav}}", nav);
  replace_all(s, "{{footer}}", footer);
  replace_all(s, "{{body}}", body);
  return s;
}

}  // namespace creepdem::report
