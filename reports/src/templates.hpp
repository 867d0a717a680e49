// The report's CSS and HTML page skeleton, compiled in from reports/templates/.
#pragma once

namespace creepdem::report {

const char* style_css();
// An HTML page with the placeholders {{title}}, {{nav}}, {{body}} and {{footer}}.
const char* page_skeleton();

}  // namespace creepdem::report
