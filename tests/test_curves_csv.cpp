// The curve format (curves.hpp): round trip, and every malformed input gives an error naming file and line.
#define BOOST_TEST_MODULE curves_csv
#include <boost/test/unit_test.hpp>
#include <creepdem/curves.hpp>
#include <creepdem/errors.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace creepdem;
namespace fs = std::filesystem;

namespace {

fs::path dir() {
  static const fs::path p = [] {
    const fs::path d = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "curves_csv";
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return p;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = dir() / name;
  std::ofstream(p) << text;
  return p;
}

std::string error_of(const fs::path& p) {
  try {
    read_curves(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader = "curve,time_s,stress_mpa,temperature_c,strain\n";

}  // namespace

BOOST_AUTO_TEST_CASE(round_trip_is_exact) {
  Curve a, b;
  a.name = "s60", b.name = "s80";
  for (int i = 0; i < 5; ++i) {
    for (Curve* c : {&a, &b}) {
      c->time_s.push_back(0.1 * i + 1.0 / 3.0);
      c->stress_mpa.push_back(i < 3 ? 0.6 : 0.0);
      c->temperature_c.push_back(40);
      c->strain.push_back(1e-3 * std::exp(0.37 * i) / 3.0);
      c->extra["compliance_per_mpa"].push_back(c->strain.back() / 0.6);
    }
  }
  b.extra["only_b"] = std::vector<double>(5, 1.0);  // not in every curve: not written
  write_curves(dir() / "rt.csv", {a, b});
  const auto r = read_curves(dir() / "rt.csv");
  BOOST_REQUIRE(r.size() == 2u);
  BOOST_TEST(r[0].name == "s60");
  BOOST_TEST(r[1].name == "s80");
  for (size_t i = 0; i < 5; ++i) {
    BOOST_TEST(r[0].time_s[i] == a.time_s[i]);  // bit-exact
    BOOST_TEST(r[1].strain[i] == b.strain[i]);
    BOOST_TEST(r[0].extra.at("compliance_per_mpa")[i] == a.extra.at("compliance_per_mpa")[i]);
  }
  BOOST_TEST(r[1].extra.count("only_b") == 0u);
  BOOST_TEST(r[0].line.front() == 2u);  // header on line 1, a's rows first
  BOOST_TEST(r[1].line.front() == 7u);
}

BOOST_AUTO_TEST_CASE(columns_in_any_order_interleaved_curves_blank_lines_and_comments) {
  const auto p = write("order.csv",
                      "# provenance comment\n"
                      "strain,curve,time_s,temperature_c,stress_mpa\n"
                      "0.001,a,0,40,0.6\n"
                      "\n"
                      "0.002,b,0,40,0.8\n"
                      "0.0011,a,10,40,0.6\r\n"
                      "  0.0021 , b , 10 , 40 , 0.8\n");
  const auto r = read_curves(p);
  BOOST_REQUIRE(r.size() == 2u);
  BOOST_TEST(r[0].size() == 2u);
  BOOST_TEST(r[1].strain[1] == 0.0021);
  BOOST_TEST(r[0].line[1] == 6u);
  BOOST_TEST(r[1].stress_mpa[0] == 0.8);
}

BOOST_AUTO_TEST_CASE(missing_file) {
  const std::string e = error_of(dir() / "does_not_exist.csv");
  BOOST_TEST(e.find("does_not_exist.csv") != std::string::npos, e);
  BOOST_TEST(e.find("cannot open") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(empty_file_and_header_only) {
  BOOST_TEST(error_of(write("empty.csv", "")).find("empty") != std::string::npos);
  const std::string e = error_of(write("header.csv", kHeader));
  BOOST_TEST(e.find("no data rows") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(missing_column) {
  const auto p = write("nocol.csv", "curve,time_s,stress_mpa,temperature_c\na,0,0.6,40\n");
  const std::string e = error_of(p);
  BOOST_TEST(e.find(p.string() + ":1:") != std::string::npos, e);
  BOOST_TEST(e.find("'strain'") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(duplicate_column) {
  const std::string e = error_of(write("dupcol.csv", "curve,time_s,stress_mpa,temperature_c,strain,strain\n"));
  BOOST_TEST(e.find(":1:") != std::string::npos, e);
  BOOST_TEST(e.find("twice") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(text_in_a_number) {
  const auto p = write("text.csv", kHeader + "a,0,0.6,40,0.001\na,10,0.6,40,0.0012x\n");
  const std::string e = error_of(p);
  BOOST_TEST(e.find(p.string() + ":3:") != std::string::npos, e);
  BOOST_TEST(e.find("'strain'") != std::string::npos, e);
  BOOST_TEST(e.find("0.0012x") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(empty_field) {
  const std::string e = error_of(write("emptyfield.csv", kHeader + "a,0,,40,0.001\n"));
  BOOST_TEST(e.find(":2:") != std::string::npos, e);
  BOOST_TEST(e.find("'stress_mpa' is empty") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(nan_and_infinity) {
  for (const char* bad : {"nan", "NaN", "inf", "-Infinity", "1e999"}) {
    const auto p = write("nan.csv", kHeader + "a,0,0.6,40,0.001\na,10,0.6,40," + bad + "\n");
    const std::string e = error_of(p);
    BOOST_TEST(e.find(p.string() + ":3:") != std::string::npos, bad << ": " << e);
  }
}

BOOST_AUTO_TEST_CASE(wrong_field_count) {
  const std::string e = error_of(write("fields.csv", kHeader + "a,0,0.6,40,0.001\na,10,0.6,40\n"));
  BOOST_TEST(e.find(":3:") != std::string::npos, e);
  BOOST_TEST(e.find("4 fields where the header has 5") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(unsorted_times) {
  const auto p = write("unsorted.csv", kHeader + "a,0,0.6,40,0.001\nb,5,0.6,40,0.001\na,20,0.6,40,0.002\na,10,0.6,40,0.003\n");
  const std::string e = error_of(p);
  BOOST_TEST(e.find(p.string() + ":5:") != std::string::npos, e);
  BOOST_TEST(e.find("before") != std::string::npos, e);
  BOOST_TEST(e.find("line 4") != std::string::npos, e);  // the row it is compared with
}

BOOST_AUTO_TEST_CASE(duplicate_times) {
  const auto p = write("dup.csv", kHeader + "a,0,0.6,40,0.001\na,10,0.6,40,0.002\na,10,0.6,40,0.003\n");
  const std::string e = error_of(p);
  BOOST_TEST(e.find(p.string() + ":4:") != std::string::npos, e);
  BOOST_TEST(e.find("duplicate") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(empty_curve_name) {
  const std::string e = error_of(write("noname.csv", kHeader + ",0,0.6,40,0.001\n"));
  BOOST_TEST(e.find(":2:") != std::string::npos, e);
  BOOST_TEST(e.find("curve name is empty") != std::string::npos, e);
}

BOOST_AUTO_TEST_CASE(find_curve_lists_the_names) {
  const auto r = read_curves(write("two.csv", kHeader + "a,0,0.6,40,0.001\nb,0,0.8,40,0.002\n"));
  BOOST_TEST(find_curve(r, "b", "two.csv").stress_mpa[0] == 0.8);
  try {
    find_curve(r, "c", "two.csv");
    BOOST_TEST(false, "no error for a missing curve");
  } catch (const Error& e) {
    const std::string m = e.what();
    BOOST_TEST(m.find("two.csv") != std::string::npos, m);
    BOOST_TEST(m.find("'c'") != std::string::npos, m);
    BOOST_TEST(m.find("a, b") != std::string::npos, m);
  }
}
