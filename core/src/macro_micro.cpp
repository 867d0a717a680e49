// Eqs. 1 and 2 and Table 2 of Ye et al. 2020 (see macro_micro.hpp for the readings chosen).
#include <creepdem/errors.hpp>
#include <creepdem/macro_micro.hpp>
#include <fmt/format.h>

#include <cmath>

namespace creepdem {

namespace {

void require_positive(double v, const char* what, const char* where) {
  if (!(v > 0) || !std::isfinite(v)) throw Error(fmt::format("{}: {} must be a finite number > 0, got {}", where, what, v));
}

void require_poisson(double nu, const char* what, const char* where) {
  if (!(nu > -1.0 && nu <= 0.5)) throw Error(fmt::format("{}: {} = {} is not a Poisson's ratio in (-1, 0.5]", where, what, nu));
}

void check_macro(const BurgersMacro& m, const char* where) {
  require_positive(m.E1, "E1", where);
  require_positive(m.E2, "E2", where);
  require_positive(m.eta1, "eta1", where);
  require_positive(m.eta2, "eta2", where);
}

}  // namespace

BurgersMicro mortar_mortar_micro(const BurgersMacro& m, double nu, double L) {
  const char* where = "mortar_mortar_micro";
  check_macro(m, where);
  require_poisson(nu, "nu", where);
  require_positive(L, "L", where);
  BurgersMicro c;
  c.k_mn = 2 * m.E1 * L, c.c_mn = 2 * m.eta1 * L;
  c.k_kn = 2 * m.E2 * L, c.c_kn = 2 * m.eta2 * L;
  c.k_ms = m.E1 * L / (1 + nu), c.c_ms = m.eta1 * L / (1 + nu);
  c.k_ks = m.E2 * L / (1 + nu), c.c_ks = m.eta2 * L / (1 + nu);
  return c;
}

BurgersMicro aggregate_mortar_micro(const BurgersMacro& m, double E_agg, double nu_agg, double nu, double L) {
  const char* where = "aggregate_mortar_micro";
  check_macro(m, where);
  require_positive(E_agg, "E_agg", where);
  require_poisson(nu_agg, "nu_agg", where);
  require_poisson(nu, "nu", where);
  require_positive(L, "L", where);
  const double G = E_agg / (2 * (1 + nu_agg));
  BurgersMicro c = mortar_mortar_micro(m, nu, L);  // the entries Eq. 2 shares with Eq. 1
  c.k_mn = 2 * E_agg * m.E1 / (E_agg + m.E1) * L;
  c.k_ms = 2 * G * m.E1 / (G * (1 + nu) + m.E1) * L;
  return c;
}

LinearMicro aggregate_aggregate_linear(double E, double nu, double L) {
  const char* where = "aggregate_aggregate_linear";
  require_positive(E, "E", where);
  require_poisson(nu, "nu", where);
  require_positive(L, "L", where);
  return {2 * E * L, E * L / (1 + nu)};
}

BurgersMacro table2(double temperature_c) {
  constexpr double MPa = 1e6;  // Table 2 prints E in MPa and eta in MPa*s
  struct Row {
    double t, E1, E2, eta1, eta2;
  };
  static constexpr Row rows[] = {
      {25, 1761.43, 1315.283, 4.03e6, 5.61e5},
      {40, 1105.924, 705.477, 2.52e6, 4.57e5},
      {60, 745.94, 480.807, 1.94e6, 3.24e5},
  };
  for (const auto& r : rows)
    if (std::abs(temperature_c - r.t) < 1e-9) return {r.E1 * MPa, r.E2 * MPa, r.eta1 * MPa, r.eta2 * MPa};
  throw Error(fmt::format("table2: the paper gives Burger's parameters at 25, 40 and 60 C only, not {} C",
                          temperature_c));
}

ParamMap burgers_params(const BurgersMicro& c, double friction) {
  ParamMap p;
  auto set = [&](const char* key, double v) { p[key].number = v; };
  set("k_mn", c.k_mn), set("c_mn", c.c_mn), set("k_kn", c.k_kn), set("c_kn", c.c_kn);
  set("k_ms", c.k_ms), set("c_ms", c.c_ms), set("k_ks", c.k_ks), set("c_ks", c.c_ks);
  set("friction", friction);
  return p;
}

}  // namespace creepdem
