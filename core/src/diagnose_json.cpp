// diagnosis.json: the machine-readable diagnosis (field meanings in diagnose.hpp).
#include <creepdem/diagnose.hpp>
#include <creepdem/json.hpp>

namespace creepdem {
namespace {

using json::escape;
using json::number;

std::string parameters_json(const std::vector<DiagnosisParameter>& ps, const std::string& indent) {
  std::string s = "[";
  for (size_t i = 0; i < ps.size(); ++i) {
    const auto& p = ps[i];
    s += fmt::format("{}\n{}{{\"name\": {}, \"unit\": {}, \"group\": {}, \"value\": {}, \"std_error\": {}, "
                     "\"meaning\": {}}}",
                     i ? "," : "", indent, escape(p.name), escape(p.unit), escape(p.group), number(p.value),
                     number(p.std_error), escape(p.meaning));
  }
  return s + (ps.empty() ? "]" : "\n" + indent.substr(2) + "]");
}

}  // namespace

std::string diagnosis_json(const Diagnosis& d) {
  std::string s = "{\n";
  s += fmt::format("  \"cause\": {},\n  \"confidence\": {},\n", escape(d.cause), number(d.confidence));
  s += "  \"evidence\": {\n    \"summary\": [";
  for (size_t i = 0; i < d.evidence.size(); ++i) s += fmt::format("{}\n      {}", i ? "," : "", escape(d.evidence[i]));
  s += fmt::format("\n    ],\n    \"signature_seen\": {},\n    \"statistics\": {{", d.signature_seen ? "true" : "false");
  for (size_t i = 0; i < d.statistics.size(); ++i)
    s += fmt::format("{}\n      {}: {{\"value\": {}, \"meaning\": {}}}", i ? "," : "", escape(d.statistics[i].key),
                     number(d.statistics[i].value), escape(d.statistics[i].meaning));
  s += "\n    }\n  },\n  \"candidates\": [";
  for (size_t i = 0; i < d.candidates.size(); ++i) {
    const auto& c = d.candidates[i];
    s += fmt::format("{}\n    {{\"cause\": {}, \"model\": {}, \"score\": {}, \"bic\": {}, \"delta_bic\": {}, "
                     "\"parameters\": {}, \"chi2\": {}, \"explained_noise_variance\": {}, \"rmse_fit\": {}, "
                     "\"rmse_heldout\": {},\n     \"description\": {},\n     \"fitted\": {}}}",
                     i ? "," : "", escape(c.cause), escape(c.model), number(c.score), number(c.bic),
                     number(c.delta_bic), c.parameters, number(c.chi2), number(c.explained), number(c.rmse_fit),
                     number(c.rmse_heldout), escape(c.description), parameters_json(c.fitted, "       "));
  }
  s += "\n  ],\n";
  s += fmt::format("  \"base\": {{\"rmse_strain\": {}, \"rmse_relative\": {}, \"rmse_over_noise\": {}, "
                   "\"rmse_heldout_strain\": {}}},\n",
                   number(d.base.rmse), number(d.base.rmse_relative), number(d.base.rmse_over_noise),
                   number(d.base.rmse_heldout));
  const auto& e = d.extended;
  s += fmt::format("  \"extended\": {{\n    \"cause\": {},\n    \"model\": {},\n    \"description\": {},\n"
                   "    \"rmse_fit_strain\": {},\n    \"rmse_heldout_strain\": {},\n    \"fitted_on\": {},\n"
                   "    \"heldout_on\": {},\n    \"parameters\": {}\n  }},\n",
                   escape(e.cause), escape(e.model), escape(e.description), number(e.rmse_fit),
                   number(e.rmse_heldout), escape(e.fitted_on), escape(e.heldout_on),
                   parameters_json(e.parameters, "      "));
  s += fmt::format("  \"gain\": {},\n  \"gain_note\": {},\n", d.gain ? number(*d.gain) : "null", escape(d.gain_note));
  s += fmt::format("  \"noise\": {{\"abs\": {}, \"rel\": {}, \"samples\": {}}},\n", number(d.noise.abs),
                   number(d.noise.rel), d.noise.samples);
  s += fmt::format("  \"inputs\": {{\"measured\": {}, \"simulated\": {}, \"samples\": {}, \"curves\": [",
                   escape(d.measured_label), escape(d.simulated_label), d.samples);
  for (size_t i = 0; i < d.curves.size(); ++i) {
    const auto& c = d.curves[i];
    s += fmt::format("{}\n    {{\"name\": {}, \"temperature_c\": {}, \"load_mpa\": {}, \"samples\": {}, "
                     "\"heldout\": {}}}",
                     i ? "," : "", escape(c.name), number(c.temperature_c), number(c.load_mpa), c.t.size(),
                     c.heldout ? "true" : "false");
  }
  s += "\n  ]}\n}\n";
  return s;
}

}  // namespace creepdem
