#pragma once
// Contact-law extension point (STYLE.md "Adding a contact model"). A law turns the geometry
// and relative motion of one contact into the force and rolling torque on body i, updates
// the contact's history (tangential spring) and reports the energy it stores and dissipates
// in this step, so the engine can close the energy balance (the rolling torque's
// dissipation excepted: the engine books it per particle, ContactForce). SI units throughout.
//
// Conventions: n is the unit normal pointing from body j (or the wall) to body i;
// v_rel is the velocity of i's material point at the contact minus j's; omega_rel is
// omega_i - omega_j. The force returned acts on i; j receives its negative.
// Threading: evaluate() and evaluate_batch() are const and called concurrently for
// different contacts.
// A new model is a file with its class and make_* function, and one row in registry.cpp
// (STYLE.md "Adding a contact model"); the engine knows models only through this interface.
#include <memory>
#include <string>

#include "config/params.hpp"
#include "sim/dem/contact/contact_batch.hpp"
#include "sim/dem/material.hpp"
#include "sim/dem/vec3.hpp"

namespace pdrig::sim::dem {

struct ContactGeometry {
  Vec3 normal;            // unit, j -> i
  double overlap_m = 0;   // > 0 in contact
  Vec3 v_rel_m_per_s;     // contact-point velocity of i relative to j
  Vec3 omega_rel_rad_per_s;
  double r_star_m = 0;
  double m_star_kg = 0;
  const PairConstants* pair = nullptr;
};

/// Per-contact state that lives as long as the contact (survives neighbour-list rebuilds).
struct ContactHistory {
  Vec3 tangential_m = Vec3::Zero();  // accumulated tangential spring displacement (i relative to j)
  double tangential_energy_j = 0;    // elastic energy stored in the tangential spring after the last step
};

struct ContactForce {
  Vec3 force_n = Vec3::Zero();         // on i
  // On i (j receives the negative). Its work is not booked per contact: it acts on the spin
  // in both half kicks of the step, so over the step it does M_r . w_n dt with w_n the
  // full-step spin, which the force evaluation (at the half-step spin) does not know; the
  // engine books -M_r . (w_i,n - w_j,n) dt per particle after the closing half kick, and
  // moves the friction book's lever-torque work to the full-step spin likewise
  // (integrator.cpp).
  Vec3 rolling_torque_nm = Vec3::Zero();
  double normal_force_n = 0;           // signed normal component (incl. damping), + repulsive
  double elastic_energy_j = 0;         // stored now (normal + tangential spring)
  double dissipated_normal_j = 0;      // this step, by the normal dashpot
  double dissipated_friction_j = 0;    // this step, tangential dashpot, Coulomb slip, stiffness change (v_rel as given)
};

class ContactLaw {
 public:
  virtual ~ContactLaw() = default;
  virtual ContactForce evaluate(const ContactGeometry& g, ContactHistory& h, double dt_s) const = 0;
  /// The engine's particle pairs, many at a time (contact_batch.hpp). The default derives
  /// each contact's geometry and calls evaluate(); a law overrides it with a kernel of the
  /// same bits (vectorised across contacts, say) and tests that it has them.
  virtual void evaluate_batch(ContactBatch& b, double dt_s) const;
  virtual std::string name() const = 0;
};

/// Builds the law named `name` from its parameter object (registry.cpp).
std::unique_ptr<ContactLaw> make_contact_law(const std::string& name, const config::Params& params);
/// Names in the registry, for messages and docs.
std::string contact_law_names();

}  // namespace pdrig::sim::dem
