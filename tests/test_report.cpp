// The report generator: fake run folders (single run, sweep, pipeline of pipelines) in a temporary folder,
// then the pages are read back: figures drawn (real PNG files), our numbers beside the paper's with the
// relative difference, trend verdicts computed from the numbers, provenance, and errors for bad input.
#define BOOST_TEST_MODULE report
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/report.hpp>
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace {

struct TempDir {
  fs::path dir;
  explicit TempDir(const std::string& name) {
    dir = fs::path(CREEPDEM_BINARY_DIR) / "test_report_tmp" / fmt::format("{}-{}", name, ::getpid());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  // CREEPDEM_KEEP_TEST_OUTPUT=1 keeps the fake runs and their reports, to look at the pages.
  ~TempDir() {
    if (!std::getenv("CREEPDEM_KEEP_TEST_OUTPUT")) fs::remove_all(dir);
  }
};

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  BOOST_REQUIRE_MESSAGE(in, "cannot read " << p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool contains(const std::string& hay, const std::string& needle) { return hay.find(needle) != std::string::npos; }

// No figure programs other than gnuplot, and no PDF, unless a test asks: the suite stays fast and the same
// whether or not weasyprint is installed.
struct Env {
  Env() {
    ::setenv("CREEPDEM_WEASYPRINT", "none", 1);
    ::unsetenv("CREEPDEM_GNUPLOT");
  }
};

bool have_gnuplot() { return std::system("gnuplot --version > /dev/null 2>&1") == 0; }

// A PNG file: the signature, and the IHDR width and height (big-endian) at bytes 16..23.
void check_png(const fs::path& p, unsigned width, unsigned height) {
  BOOST_REQUIRE_MESSAGE(fs::exists(p), p << " missing");
  const std::string s = read(p);
  BOOST_REQUIRE_GT(s.size(), 2000u);
  BOOST_CHECK(s.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  auto be32 = [&](size_t at) {
    return (unsigned(uint8_t(s[at])) << 24) | (unsigned(uint8_t(s[at + 1])) << 16) | (unsigned(uint8_t(s[at + 2])) << 8) |
           unsigned(uint8_t(s[at + 3]));
  };
  BOOST_CHECK_EQUAL(be32(16), width);
  BOOST_CHECK_EQUAL(be32(20), height);
}

// A Burger's-body creep curve under `sigma` MPa: 10 s ramp, hold to 3 h, then `recovery_s` unloaded.
// `n` rows during the hold, so plotting must thin them.
std::string curve_rows(const std::string& name, double sigma, double e1, double temperature, size_t n, double recovery_s) {
  const double eta1 = 2.52e6, e2 = 705.477, eta2 = 4.57e5, hold = 10800;
  auto creep = [&](double t) { return t <= 0 ? 0.0 : 1.0 / e1 + t / eta1 + (1 - std::exp(-t * e2 / eta2)) / e2; };
  std::string s;
  for (int k = 0; k <= 10; ++k) s += fmt::format("{},{},{},{},{:.9g}\n", name, k * 1.0, sigma * k / 10, temperature, sigma * k / 10 / e1);
  for (size_t k = 1; k <= n; ++k) {
    const double t = 10 + (hold - 10) * double(k) / double(n);
    s += fmt::format("{},{:.9g},{},{},{:.9g}\n", name, t, sigma, temperature, sigma * creep(t - 10));
  }
  for (int k = 1; k <= 20 && recovery_s > 0; ++k) {
    const double t = hold + recovery_s * k / 20;
    s += fmt::format("{},{:.9g},0,{},{:.9g}\n", name, t, temperature, sigma * (creep(t - 10) - creep(t - hold)));
  }
  return s;
}

const char* kHeader = "curve,time_s,stress_mpa,temperature_c,strain\n";

std::string summary_json(const std::string& pipeline, uint64_t seed, double temperature, const std::string& results) {
  return fmt::format(R"({{
  "pipeline": "{}", "source": "pipelines/{}.yaml", "seed": {}, "temperature_c": {}, "fidelity": "quick",
  "results": {{ {} }},
  "stages": [
    {{"name": "gradation", "plugin": "gradation", "version": "1.2.0", "wall_s": 0.5}},
    {{"name": "loading", "plugin": "loading", "version": "0.9.1", "wall_s": 120.25}}
  ],
  "specimen": {{"particles": 12345, "clumps": 67, "contacts": 54321, "mass_scale": 1e6}},
  "provenance": {{"creepdem_commit": "abc123def456", "machine": "Linux 6.1 x86_64, 2 hardware threads, Test CPU", "threads": 2, "wall_s": 125.5}}
}}
)",
                     pipeline, pipeline, seed, temperature, results);
}

// A single run like the creep validation study (Figures 6 and 9).
void make_single(const fs::path& dir) {
  write(dir / "summary.json",
        summary_json("creep_validation", 7, 40,
                     R"("creep_rate_initial_per_s": 3.0e-6, "creep_strain_end_of_hold": 0.0021, "burgers_fit_r2": 0.9985, "note": "text value")"));
  write(dir / "curves.csv", std::string(kHeader) + curve_rows("simulated", 0.6, 1105.924, 40, 5000, 1800));
  write(dir / "table3_audit.csv", "contact type,k_mn (N/mm),paper,ratio\nmortar-mortar,2211.8,2.20,1005.4\n\"aggregate, mortar\",2167.3,2.20,985.1\n");
  write(dir / "log.txt", "[    0.00 s] pipeline creep_validation\n");
  write(dir / "resolved.yaml", R"Y(name: creep_validation
source: pipelines/creep_validation.yaml
settings: {seed: 7, temperature_c: 40, fidelity: quick}
stages:
  - {name: gradation, plugin: gradation, version: 1.2.0, params: {}}
report:
  title: "Creep validation: uniaxial creep at 0.6 MPa, 40 C"
  text: "A 40 x 40 x 80 mm specimen under 0.6 MPa for 3 h."
  paper: "Figures 6 and 9"
  figures:
    - {id: fig9, title: "Axial strain vs time", paper: "Figure 9: simulated and measured creep curves", x: time_h, y: strain, curves: "*"}
    - {id: fig12b, title: "Creep compliance", x: time_s, y: compliance, curves: "simulated"}
  compare:
    - {key: creep_rate_initial_per_s, label: "initial creep rate", paper: 3.67e-6, unit: "1/s", where: "Section 2.3"}
    - {key: burgers_fit_r2, label: "R^2 of the Burger's fit", paper: 0.999, unit: "-", tolerance: 0.01}
  tables:
    - {title: "Table 3 audit", csv: table3_audit.csv}
    - {title: "Creep results", columns: [creep_strain_end_of_hold, {key: creep_rate_initial_per_s, label: "initial rate", unit: "1e-6/s", scale: 1e6}]}
)Y");
}

struct MemberSpec {
  std::string label, axis, value;
  double sigma, compliance, strain;
};

// A sweep over the stress level: the compliance is the same at every stress (a linear model), the strain
// rises with the stress.
void make_stress_sweep(const fs::path& dir) {
  const std::vector<MemberSpec> members = {{"001_stress=0.4MPa", "stages.loading.stress", "0.4 MPa", 0.4, 2.0e-3, 0.8e-3},
                                           {"002_stress=0.6MPa", "stages.loading.stress", "0.6 MPa", 0.6, 2.0005e-3, 1.2e-3},
                                           {"003_stress=0.8MPa", "stages.loading.stress", "0.8 MPa", 0.8, 1.9998e-3, 1.6e-3}};
  std::string sweep = "{\n  \"pipeline\": \"stress_levels\",\n  \"members\": [";
  std::string curves = kHeader;
  for (size_t k = 0; k < members.size(); ++k) {
    const auto& m = members[k];
    const std::string results = fmt::format(R"("creep_compliance_end_of_hold_per_mpa": {}, "creep_strain_end_of_hold": {})", m.compliance, m.strain);
    sweep += fmt::format("{}\n    {{\"member\": \"{}\", \"overrides\": {{\"{}\": \"{}\"}}, \"summary\": {}}}", k ? "," : "", m.label,
                         m.axis, m.value, summary_json("stress_levels", 1, 40, results));
    write(dir / m.label / "summary.json", summary_json("stress_levels", 1, 40, results));
    curves += curve_rows(m.label + "/simulated", m.sigma, 1105.924, 40, 400, 0);
  }
  sweep += "\n  ],\n  \"wall_s\": 400.5\n}\n";
  write(dir / "sweep_summary.json", sweep);
  write(dir / "curves.csv", curves);
  write(dir / "resolved.yaml", R"Y(name: stress_levels
source: pipelines/stress_levels.yaml
settings: {seed: 1, temperature_c: 40, fidelity: quick}
stages: []
report:
  title: "Stress levels (Figure 12)"
  figures:
    - {id: fig12a, title: "Creep strain", x: time_s, y: strain, points: "001_*"}
    - {id: fig12b, title: "Creep compliance", x: time_s, y: compliance, y_label: "compliance (1/MPa)"}
  trends:
    - statement: "compliance rises with stress level"
      metric: creep_compliance_end_of_hold_per_mpa
      expect: increasing
      paper: "Figure 12b"
      why_if_disagree: "With linear viscoelastic contacts and no slip, compliance cannot depend on stress."
    - {statement: "creep strain rises with stress level", over: stages.loading.stress, metric: creep_strain_end_of_hold, expect: increasing}
    - {statement: "strain falls with stress (made up, to be opposite)", metric: curve.strain.hold_end, expect: decreasing}
    - {statement: "the curves differ between stress levels", metric: curve.strain, expect: differs, tolerance: 0.05}
sweep:
  stages.loading.stress: [0.4 MPa, 0.6 MPa, 0.8 MPa]
)Y");
}

// A Weibull-m sweep written in the order inf, 2, 5 with two seeds each: the trend is over the numbers
// (2 < 5 < inf), averaged over the seeds.
void make_weibull_sweep(const fs::path& dir) {
  struct M {
    std::string m;
    uint64_t seed;
    double strain;
  };
  const std::vector<M> ms = {{"inf", 1, 1.30e-3}, {"inf", 2, 1.32e-3}, {"2", 1, 1.52e-3}, {"2", 2, 1.48e-3}, {"5", 1, 1.41e-3}, {"5", 2, 1.39e-3}};
  std::string sweep = "{\n  \"pipeline\": \"weibull_aggregate\",\n  \"members\": [";
  std::string curves = kHeader;
  for (size_t k = 0; k < ms.size(); ++k) {
    const std::string label = fmt::format("{:03d}_m={}_seed={}", k + 1, ms[k].m, ms[k].seed);
    const std::string summary = summary_json("weibull_aggregate", ms[k].seed, 40, fmt::format(R"("creep_strain_end_of_hold": {})", ms[k].strain));
    sweep += fmt::format("{}\n    {{\"member\": \"{}\", \"overrides\": {{\"stages.weibull.m\": \"{}\", \"settings.seed\": \"{}\"}}, \"summary\": {}}}",
                         k ? "," : "", label, ms[k].m, ms[k].seed, summary);
    curves += curve_rows(label + "/simulated", 0.6, 1105.924 * ms[k].strain / 1.3e-3, 40, 50, 0);
  }
  write(dir / "sweep_summary.json", sweep + "\n  ],\n  \"wall_s\": 99\n}\n");
  write(dir / "curves.csv", curves);
  write(dir / "resolved.yaml", R"Y(name: weibull_aggregate
source: pipelines/weibull_aggregate.yaml
report:
  title: "Aggregate homogeneity (Figure 14)"
  trends:
    - {statement: "creep strain falls as the aggregate m rises", over: stages.weibull.m, metric: creep_strain_end_of_hold, expect: decreasing}
    - {statement: "seeds give different strains", over: settings.seed, metric: creep_strain_end_of_hold, expect: differs, tolerance: 0.001}
sweep:
  stages.weibull.m: [inf, 2, 5]
  settings.seed: [1, 2]
)Y");
}

// The trend block of `statement` on the page: its verdict class and text.
std::string trend_verdict(const std::string& page, const std::string& statement) {
  const size_t at = page.find("</span> " + statement + "</h3>");
  BOOST_REQUIRE_MESSAGE(at != std::string::npos, "no trend block for '" << statement << "'");
  const size_t open = page.rfind("<div class=\"trend ", at);
  BOOST_REQUIRE(open != std::string::npos);
  const size_t q = page.find('"', open + 18);
  return page.substr(open + 18, q - open - 18);
}

std::vector<std::pair<double, double>> dat_rows(const fs::path& p) {
  std::vector<std::pair<double, double>> rows;
  std::istringstream in(read(p));
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    double x, y;
    std::istringstream(line) >> x >> y;
    rows.emplace_back(x, y);
  }
  return rows;
}

}  // namespace

BOOST_FIXTURE_TEST_SUITE(report, Env)

BOOST_AUTO_TEST_CASE(single_run_page_has_figures_compare_table_and_provenance) {
  TempDir tmp("single");
  make_single(tmp.dir);
  creepdem::write_report(tmp.dir);
  const fs::path rep = tmp.dir / "report";
  const std::string index = read(rep / "index.html");
  BOOST_CHECK(contains(index, "href=\"creep_validation.html\""));
  BOOST_CHECK(contains(index, "Creep validation: uniaxial creep at 0.6 MPa, 40 C"));
  const std::string page = read(rep / "creep_validation.html");

  // Figures: drawn PNGs (960 x 600), SVG beside them, embedded in the page.
  if (have_gnuplot()) {
    for (const char* id : {"fig9", "fig12b"}) {
      check_png(rep / "figures" / fmt::format("creep_validation_{}.png", id), 960, 600);
      BOOST_CHECK_GT(fs::file_size(rep / "figures" / fmt::format("creep_validation_{}.svg", id)), 1000u);
      BOOST_CHECK(contains(page, fmt::format("<img src=\"figures/creep_validation_{}.png\"", id)));
    }
  }
  BOOST_CHECK(contains(page, "Paper: Figure 9: simulated and measured creep curves"));
  // Thinned for drawing: far fewer than the 5031 rows, the first and last row kept, time in hours.
  const auto fig9 = dat_rows(rep / "figures" / "creep_validation_fig9.dat");
  BOOST_CHECK_LT(fig9.size(), 2500u);
  BOOST_CHECK_GT(fig9.size(), 50u);
  BOOST_CHECK_SMALL(fig9.front().first, 1e-12);
  BOOST_CHECK_CLOSE(fig9.back().first, (10800.0 + 1800.0) / 3600.0, 1e-6);
  // Compliance only under load: no point after the 3 h hold, and strain / stress at its end.
  const auto fig12b = dat_rows(rep / "figures" / "creep_validation_fig12b.dat");
  BOOST_CHECK_CLOSE(fig12b.back().first, 10800.0, 1e-6);
  const double j_end = 1 / 1105.924 + 10790 / 2.52e6 + (1 - std::exp(-10790 * 705.477 / 4.57e5)) / 705.477;
  BOOST_CHECK_CLOSE(fig12b.back().second, j_end, 1e-4);

  // Our numbers beside the paper's, with the relative difference computed from them.
  BOOST_CHECK(contains(page, "<td class=\"num\">3.67e-06</td>"));
  BOOST_CHECK(contains(page, "<td class=\"num\">3e-06</td>"));
  BOOST_CHECK(contains(page, fmt::format("{:+.1f} %", 100 * (3.0e-6 - 3.67e-6) / 3.67e-6)));  // -18.3 %
  BOOST_CHECK(contains(page, fmt::format("{:+.1f} %", 100 * (0.9985 - 0.999) / 0.999)));     // -0.1 %
  BOOST_CHECK(contains(page, "<td>yes (±1 %)</td>"));
  // Tables: the CSV the run wrote (a quoted comma kept in its cell) and results columns with a scale.
  BOOST_CHECK(contains(page, "<td>aggregate, mortar</td>"));
  BOOST_CHECK(contains(page, "<td class=\"num\">1005.4</td>"));
  BOOST_CHECK(contains(page, "<th>initial rate (1e-6/s)</th>"));
  BOOST_CHECK(contains(page, "<td class=\"num\">3</td>"));
  // Provenance: commit, machine, seed, plugins with versions, wall time, resolved pipeline.
  BOOST_CHECK(contains(page, "abc123def456"));
  BOOST_CHECK(contains(page, "Test CPU"));
  BOOST_CHECK(contains(page, "<dt>seed</dt><dd>7</dd>"));
  BOOST_CHECK(contains(page, "<td>loading</td><td>0.9.1</td>"));
  BOOST_CHECK(contains(page, "125.5 s (2 min 06 s)"));
  BOOST_CHECK(contains(page, "source: pipelines/creep_validation.yaml"));
  BOOST_CHECK(fs::exists(rep / "style.css") && fs::exists(rep / "full.html"));
  BOOST_CHECK(contains(read(rep / "full.html"), "<section class=\"study\" id=\"creep_validation\">"));

  // A run folder given relative to the current folder (as on the command line) draws the same figures.
  if (have_gnuplot()) {
    const fs::path cwd = fs::current_path();
    fs::remove_all(rep);
    fs::current_path(tmp.dir.parent_path());
    creepdem::write_report(tmp.dir.filename());
    fs::current_path(cwd);
    check_png(rep / "figures" / "creep_validation_fig9.png", 960, 600);
  }
}

BOOST_AUTO_TEST_CASE(sweep_trends_agree_and_disagree_from_the_numbers) {
  TempDir tmp("sweep");
  make_stress_sweep(tmp.dir);
  creepdem::write_report(tmp.dir);
  const std::string page = read(tmp.dir / "report" / "stress_levels.html");
  // Compliance: 2.0e-3, 2.0005e-3, 1.9998e-3 -> change -0.01 % of the mean, within 1 %: flat, DISAGREES, with the why.
  BOOST_CHECK_EQUAL(trend_verdict(page, "compliance rises with stress level"), "disagrees");
  const double mean = (2.0e-3 + 2.0005e-3 + 1.9998e-3) / 3;
  BOOST_CHECK(contains(page, fmt::format("{:+.2f} %", 100 * (1.9998e-3 - 2.0e-3) / mean)));
  BOOST_CHECK(contains(page, "flat: the change"));
  BOOST_CHECK(contains(page, "With linear viscoelastic contacts and no slip, compliance cannot depend on stress."));
  // Strain: 0.8e-3, 1.2e-3, 1.6e-3 -> +66.67 % of the mean: AGREES.
  BOOST_CHECK_EQUAL(trend_verdict(page, "creep strain rises with stress level"), "agrees");
  BOOST_CHECK(contains(page, fmt::format("{:+.2f} %", 100 * (1.6e-3 - 0.8e-3) / 1.2e-3)));
  BOOST_CHECK(contains(page, "0.0008 at 0.4 MPa, 0.0012 at 0.6 MPa, 0.0016 at 0.8 MPa"));
  // From the curves: the strain at the end of the hold rises, the made-up "falls" trend is opposite.
  BOOST_CHECK_EQUAL(trend_verdict(page, "strain falls with stress (made up, to be opposite)"), "disagrees");
  BOOST_CHECK(contains(page, "opposite: it rises by"));
  // Whole curves proportional to the stress differ far more than 5 %.
  BOOST_CHECK_EQUAL(trend_verdict(page, "the curves differ between stress levels"), "agrees");
  // The index lists every verdict.
  const std::string index = read(tmp.dir / "report" / "index.html");
  BOOST_CHECK(contains(index, "2 <span class=\"verdict agrees\">AGREES</span> 2 <span class=\"verdict disagrees\">DISAGREES</span>"));
  // One curve per member in the strain figure, labelled without the running number.
  const std::string gp = read(tmp.dir / "report" / "figures" / "stress_levels_fig12a.gp");
  BOOST_CHECK(contains(gp, "title 'stress=0.4MPa'"));
  BOOST_CHECK(contains(gp, "index 2 using 1:2 with lines"));
  BOOST_CHECK(contains(gp, "index 0 using 1:2 with points"));  // `points: "001_*"`
  BOOST_CHECK(contains(page, "sweep of 3 runs over stages.loading.stress"));
}

BOOST_AUTO_TEST_CASE(studies_run_has_an_index_and_one_page_per_study) {
  TempDir tmp("studies");
  make_single(tmp.dir / "creep_validation");
  make_stress_sweep(tmp.dir / "stress_levels");
  make_weibull_sweep(tmp.dir / "weibull_aggregate");
  write(tmp.dir / "summary.json", R"({"pipeline": "paper", "studies": [
    {"study": "creep_validation", "folder": "creep_validation", "wall_s": 125.5},
    {"study": "stress_levels", "folder": "stress_levels", "wall_s": 400.5},
    {"study": "weibull_aggregate", "folder": "weibull_aggregate", "wall_s": 99}], "wall_s": 625})");
  write(tmp.dir / "resolved.yaml", "name: paper\nreport: {title: \"Every study of Ye et al. (2020)\"}\nstudies: [a.yaml, b.yaml, c.yaml]\n");
  creepdem::write_report(tmp.dir);
  const fs::path rep = tmp.dir / "report";
  const std::string index = read(rep / "index.html");
  BOOST_CHECK(contains(index, "Every study of Ye et al. (2020)"));
  for (const char* s : {"creep_validation", "stress_levels", "weibull_aggregate"}) {
    BOOST_CHECK(fs::exists(rep / (std::string(s) + ".html")));
    BOOST_CHECK(contains(index, fmt::format("<a href=\"{}.html\">{}</a>", s, s)));
  }
  // Provenance links reach the study's files from report/.
  BOOST_CHECK(contains(read(rep / "creep_validation.html"), "href=\"../creep_validation/log.txt\""));
  // Weibull m: the means 1.5e-3 (m = 2), 1.4e-3 (5), 1.31e-3 (inf) fall once ordered by m; in sweep order they would not.
  const std::string weibull = read(rep / "weibull_aggregate.html");
  BOOST_CHECK_EQUAL(trend_verdict(weibull, "creep strain falls as the aggregate m rises"), "agrees");
  BOOST_CHECK(contains(weibull, "0.0015 at 2 (mean of 2, 0.00148–0.00152), 0.0014 at 5"));
  BOOST_CHECK(contains(weibull, fmt::format("{:+.2f} %", 100 * (1.31e-3 - 1.5e-3) / ((1.5e-3 + 1.4e-3 + 1.31e-3) / 3))));
  // Seeds: means 1.41e-3 and 1.3967e-3, spread 0.95 % > 0.1 %.
  BOOST_CHECK_EQUAL(trend_verdict(weibull, "seeds give different strains"), "agrees");
  // The trend table of the index has every study's verdicts: 2 + 2 agree in the sweeps, 2 disagree.
  size_t agrees = 0, disagrees = 0;
  const std::string table = index.substr(index.find("<h2>Trends the paper states, and ours</h2>"));
  for (size_t p = table.find("verdict agrees\">AGREES</span></td>"); p != std::string::npos; p = table.find("verdict agrees\">AGREES</span></td>", p + 1)) ++agrees;
  for (size_t p = table.find("verdict disagrees\">DISAGREES</span></td>"); p != std::string::npos; p = table.find("verdict disagrees\">DISAGREES</span></td>", p + 1)) ++disagrees;
  BOOST_CHECK_EQUAL(agrees, 4u);
  BOOST_CHECK_EQUAL(disagrees, 2u);
}

BOOST_AUTO_TEST_CASE(missing_gnuplot_is_said_plainly) {
  TempDir tmp("nognuplot");
  make_single(tmp.dir);
  ::setenv("CREEPDEM_GNUPLOT", "none", 1);
  BOOST_CHECK_NO_THROW(creepdem::write_report(tmp.dir));
  const std::string page = read(tmp.dir / "report" / "creep_validation.html");
  BOOST_CHECK(contains(page, "gnuplot was not found"));
  BOOST_CHECK(!fs::exists(tmp.dir / "report" / "figures" / "creep_validation_fig9.png"));
  BOOST_CHECK_GT(fs::file_size(tmp.dir / "report" / "figures" / "creep_validation_fig9.gp"), 200u);
  BOOST_CHECK_GT(fs::file_size(tmp.dir / "report" / "figures" / "creep_validation_fig9.dat"), 1000u);
  // A named program that cannot run: the page shows the failure, nothing throws.
  ::setenv("CREEPDEM_GNUPLOT", "/nonexistent/gnuplot", 1);
  BOOST_CHECK_NO_THROW(creepdem::write_report(tmp.dir));
  BOOST_CHECK(contains(read(tmp.dir / "report" / "creep_validation.html"), "failed (exit status 127)"));
  ::unsetenv("CREEPDEM_GNUPLOT");
}

BOOST_AUTO_TEST_CASE(pdf_is_made_when_a_converter_is_there) {
  TempDir tmp("pdf");
  make_single(tmp.dir);
  ::setenv("CREEPDEM_GNUPLOT", "none", 1);
  // A stand-in for weasyprint (same arguments: input HTML, output PDF), so the test does not need it installed.
  const fs::path fake = tmp.dir / "fake_weasyprint.sh";
  write(fake, "#!/bin/sh\n[ -f \"$1\" ] && printf '%%PDF-1.4 stand-in for %s' \"$1\" > \"$2\"\n");
  fs::permissions(fake, fs::perms::owner_all);
  ::setenv("CREEPDEM_WEASYPRINT", fake.c_str(), 1);
  creepdem::write_report(tmp.dir);
  BOOST_CHECK_EQUAL(read(tmp.dir / "report" / "report.pdf"), "%PDF-1.4 stand-in for full.html");
  BOOST_CHECK(contains(read(tmp.dir / "report" / "index.html"), "<a href=\"report.pdf\">report.pdf</a>"));
  // A converter that fails: no PDF (the older one is removed), no link, no error.
  write(fake, "#!/bin/sh\nexit 3\n");
  creepdem::write_report(tmp.dir);
  BOOST_CHECK(!fs::exists(tmp.dir / "report" / "report.pdf"));
  BOOST_CHECK(!contains(read(tmp.dir / "report" / "index.html"), "<a href=\"report.pdf\">"));
  ::unsetenv("CREEPDEM_GNUPLOT");
}

// The error message of write_report(dir), or "" when it does not throw.
std::string error_of(const fs::path& dir) {
  try {
    creepdem::write_report(dir);
  } catch (const creepdem::Error& e) {
    return e.what();
  }
  return "";
}

BOOST_AUTO_TEST_CASE(bad_input_names_the_file) {
  TempDir tmp("bad");
  const fs::path empty = tmp.dir / "empty";
  fs::create_directories(empty);
  std::string msg = error_of(empty);
  BOOST_CHECK_MESSAGE(contains(msg, (empty / "summary.json").string()), msg);

  const fs::path broken = tmp.dir / "broken";
  make_single(broken);
  write(broken / "summary.json", "{\"pipeline\": \"x\", \"results\": {");
  msg = error_of(broken);
  BOOST_CHECK_MESSAGE(contains(msg, (broken / "summary.json").string()) && contains(msg, "malformed JSON"), msg);

  const fs::path no_curves = tmp.dir / "no_curves";
  make_single(no_curves);
  fs::remove(no_curves / "curves.csv");
  msg = error_of(no_curves);
  BOOST_CHECK_MESSAGE(contains(msg, (no_curves / "curves.csv").string()), msg);

  const fs::path bad_csv = tmp.dir / "bad_csv";
  make_single(bad_csv);
  write(bad_csv / "curves.csv", std::string(kHeader) + "simulated,0,0,40,0\nsimulated,1,0.1,40,abc\n");
  msg = error_of(bad_csv);
  BOOST_CHECK_MESSAGE(contains(msg, (bad_csv / "curves.csv").string() + ":3") && contains(msg, "'abc'"), msg);

  const fs::path bad_sweep = tmp.dir / "bad_sweep";
  make_stress_sweep(bad_sweep);
  write(bad_sweep / "sweep_summary.json", "[1, 2");
  msg = error_of(bad_sweep);
  BOOST_CHECK_MESSAGE(contains(msg, (bad_sweep / "sweep_summary.json").string()), msg);

  const fs::path bad_report = tmp.dir / "bad_report";
  make_single(bad_report);
  std::string yaml = read(bad_report / "resolved.yaml");
  yaml.replace(yaml.find("curves: \"simulated\""), 19, "curvs: \"simulated\"");
  write(bad_report / "resolved.yaml", yaml);
  msg = error_of(bad_report);
  BOOST_CHECK_MESSAGE(contains(msg, (bad_report / "resolved.yaml").string()) && contains(msg, "unknown key 'curvs'") &&
                          contains(msg, "report.figures[1]"),
                      msg);
  BOOST_CHECK(!fs::exists(bad_report / "report" / "index.html"));
}

BOOST_AUTO_TEST_CASE(report_section_is_checked_before_a_run) {
  BOOST_CHECK_NO_THROW(creepdem::check_report_section(YAML::Node(), "p.yaml"));
  BOOST_CHECK_NO_THROW(creepdem::check_report_section(
      YAML::Load("{trends: [{statement: s, metric: creep_strain_end_of_hold, expect: decreasing}]}"), "p.yaml"));
  try {
    creepdem::check_report_section(YAML::Load("{trends: [{statement: s, metric: m, expect: rising}]}"), "p.yaml");
    BOOST_ERROR("expect: rising was accepted");
  } catch (const creepdem::Error& e) {
    BOOST_CHECK_MESSAGE(contains(e.what(), "p.yaml") && contains(e.what(), "'rising' is not one of: increasing, decreasing, differs"), e.what());
  }
  BOOST_CHECK_THROW(creepdem::check_report_section(YAML::Load("{compare: [{key: k}]}"), "p.yaml"), creepdem::Error);  // no paper value
  BOOST_CHECK_THROW(creepdem::check_report_section(YAML::Load("{figures: [{id: a}, {id: a}]}"), "p.yaml"), creepdem::Error);
  BOOST_CHECK_THROW(creepdem::check_report_section(YAML::Load("{trends: [{statement: s, metric: curve.strain, expect: increasing}]}"), "p.yaml"),
                    creepdem::Error);

  // A pipeline of pipelines: each study file is checked, and the error names the study file and its line.
  TempDir tmp("sections");
  write(tmp.dir / "paper.yaml", "name: paper\nstudies: [a.yaml, sub/b.yaml]\nreport: {title: all}\n");
  write(tmp.dir / "a.yaml", "name: a\nreport:\n  figures:\n    - {id: f, y: strain}\n");
  write(tmp.dir / "sub" / "b.yaml", "name: b\nreport:\n  compare:\n    - {key: k, paper: 1}\n    - {key: k, paper: 2, units: MPa}\n");
  try {
    creepdem::check_report_sections(tmp.dir / "paper.yaml");
    BOOST_ERROR("the unknown key 'units' in sub/b.yaml was accepted");
  } catch (const creepdem::Error& e) {
    BOOST_CHECK_MESSAGE(contains(e.what(), (tmp.dir / "sub" / "b.yaml").string() + ":5: report.compare[1]") &&
                            contains(e.what(), "unknown key 'units'"),
                        e.what());
  }
  write(tmp.dir / "sub" / "b.yaml", "name: b\nreport:\n  compare:\n    - {key: k, paper: 1}\n");
  BOOST_CHECK_NO_THROW(creepdem::check_report_sections(tmp.dir / "paper.yaml"));
}

BOOST_AUTO_TEST_SUITE_END()
