#pragma once
// Half neighbour list of the particle pairs (CSR by owner i < j, docs/model.md section 3:
// Verlet lists with a skin) with each pair's contact history, which survives rebuilds and
// re-sorts, and the partner's share of each pair's force, stored in partner order so a
// particle gathers its shares contiguously and in a fixed order (the bits do not depend
// on the thread count). Built by the engine's list builds (neighbour_search.cpp); read and
// written by its force pass, each pair by the thread owning its owner i.
#include <cstddef>
#include <vector>

#include "sim/dem/contact/contact_law.hpp"
#include "sim/dem/vec3.hpp"

namespace pdrig::sim::dem {

struct PairList {
  struct Share {  // on the partner j [N, N m]; zero for pairs not in contact
    Vec3 force_n, torque_nm;
  };
  /// What one thread found for its range of owners, in owner order.
  struct Part {
    std::vector<int> count, j;
    std::vector<ContactHistory> history;
  };

  std::vector<int> offset, j;  // pairs of owner i: [offset[i], offset[i + 1])
  std::vector<ContactHistory> history;
  std::vector<unsigned char> active;  // in contact at the last force pass
  std::vector<Share> share;           // by slot (partner order)
  // The rolling torque of each pair on its partner j [N m], by slot, zero when not in
  // contact; empty unless assembled `with_rolling` (the engine's rolling book, integrator.cpp).
  std::vector<Vec3> rolling_share;
  std::vector<int> slot;              // pair -> its slot
  std::vector<int> partner_offset, partner_pair;  // slots of partner j: [partner_offset[j], ...)

  std::size_t size() const { return j.size(); }
  /// The history of pair (i, partner) in this list (partners sorted), or a fresh one.
  ContactHistory history_of(std::size_t i, int partner) const;
  /// The list of n particles from the threads' parts, in part order; every pair marked
  /// active (the first force pass clears those not touching) and its shares zero.
  void assemble(const std::vector<Part>& parts, std::size_t n, bool with_rolling);
  /// Keeps the pairs with a history, renumbered by new_index (old index -> new), as a
  /// list sorted by owner and partner that serves only history_of() until assemble().
  void renumber(const std::vector<int>& new_index);
};

}  // namespace pdrig::sim::dem
