// The extended macro models that are not linear viscoelastic (see diagnose_models.hpp for the interface).
#pragma once
#include <creepdem/diagnose_models.hpp>

namespace creepdem::diagnose {

// stress_nonlinearity: Burger's body with Cross-type dashpots, rate = (s/eta)(1 + (|s|/sc)^(n-1)) with s the
// dashpot's stress (Maxwell: the applied stress; Kelvin: stress minus the Kelvin spring's): Newtonian below
// the crossover stress sc, a power law of exponent n >= 1 above it (sc per dashpot, one n). The Newtonian
// floor matters: the dashpots of a recovery work at low stress. A law that cannot follow both the loading
// and the recovery kinetics loses to a model of another cause that happens to be more flexible there: with a
// pure power law, or with Eyring dashpots, in this place, nonlinear data of another law than the model's
// were named viscoplastic_flow in 1-3 of 30 draws; the Cross form names Eyring, Cross and power-law data.
std::unique_ptr<MacroModel> make_cross_model();
// tertiary_damage: Burger's body under the Kachanov effective stress s/(1-D), dD/dt = A (|s|/(1-D))^chi,
// parameterised by the rupture time at sigma_ref and chi.
std::unique_ptr<MacroModel> make_damage_model();
// viscoplastic_flow: Burger's body in series with a strain-hardening viscoplastic element that flows only
// under compression and never recovers: d(e_vp^(1+q))/dt = e_a^(1+q) (s/sigma_ref)^m / t_ref.
std::unique_ptr<MacroModel> make_viscoplastic_model();

}  // namespace creepdem::diagnose
