// `creepdem report RUN_DIR`: (re)writes RUN_DIR/report/ from a finished run folder (single run, sweep or a
// pipeline of pipelines). `creepdem run` writes the same report at the end of every run.
#include <creepdem/report.hpp>
#include <fmt/format.h>

#include "commands.hpp"

namespace creepdem::cli {

std::function<int()> add_report_command(CLI::App& app, const Common& common) {
  auto dir = std::make_shared<std::string>();
  auto* sub = app.add_subcommand("report", "write RUN_DIR/report/index.html: figures, the paper's numbers beside ours, "
                                           "trend verdicts, provenance");
  sub->add_option("run_dir", *dir, "a run folder written by `creepdem run`")->required()->check(CLI::ExistingDirectory);
  sub->footer("Figures need gnuplot (Debian: gnuplot-nox); a PDF is made when weasyprint is installed. "
              "CREEPDEM_GNUPLOT / CREEPDEM_WEASYPRINT name other programs (\"none\": skip).");
  return [dir]() {
    write_report(*dir);
    fmt::print("report written: {}\n", (std::filesystem::path(*dir) / "report" / "index.html").string());
    return 0;
  };
}

}  // namespace creepdem::cli
