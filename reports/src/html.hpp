// Small HTML helpers and the page skeleton.
#pragma once
#include <string>

namespace creepdem::report {

std::string esc(const std::string& s);  // & < > " escaped
// A relative file path for href/src: bytes other than letters, digits and -._~/=+, percent-encoded.
std::string url(const std::string& path);
// Text from the pipeline (title, text, why): escaped, blank lines start a new paragraph.
std::string paragraphs(const std::string& s, const std::string& css_class = "");
// A whole page from the skeleton in reports/templates/page.html.
std::string page(const std::string& title, const std::string& nav, const std::string& body, const std::string& footer);

}  // namespace creepdem::report
