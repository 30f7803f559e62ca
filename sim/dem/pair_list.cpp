// Half neighbour list with contact history; model in pair_list.hpp.
#include "sim/dem/pair_list.hpp"

#include <algorithm>
#include <cassert>

namespace pdrig::sim::dem {

ContactHistory PairList::history_of(std::size_t i, int partner) const {
  if (i + 1 >= offset.size()) return ContactHistory{};
  const int* b = j.data() + offset[i];
  const int* e = j.data() + offset[i + 1];
  const int* it = std::lower_bound(b, e, partner);
  return it != e && *it == partner ? history[it - j.data()] : ContactHistory{};
}

void PairList::assemble(const std::vector<Part>& parts, std::size_t n, bool with_rolling) {
  offset.assign(n + 1, 0);
  j.clear();
  history.clear();
  std::size_t total = 0;
  for (const Part& p : parts) total += p.j.size();
  j.reserve(total);
  history.reserve(total);
  std::size_t i = 0;
  for (const Part& p : parts) {
    for (int c : p.count) { offset[i + 1] = offset[i] + c; ++i; }
    j.insert(j.end(), p.j.begin(), p.j.end());
    history.insert(history.end(), p.history.begin(), p.history.end());
  }
  assert(i == n);
  share.assign(total, Share{Vec3::Zero(), Vec3::Zero()});
  rolling_share.assign(with_rolling ? total : 0, Vec3::Zero());
  active.assign(total, 1);
  // Partner (transpose) lists in increasing pair order: the fixed gather order.
  partner_offset.assign(n + 1, 0);
  for (int pj : j) ++partner_offset[pj + 1];
  for (std::size_t k = 0; k < n; ++k) partner_offset[k + 1] += partner_offset[k];
  partner_pair.assign(total, 0);
  slot.assign(total, 0);
  std::vector<int> fill(partner_offset.begin(), partner_offset.end() - 1);
  for (std::size_t p = 0; p < total; ++p) {
    slot[p] = fill[j[p]]++;
    partner_pair[slot[p]] = static_cast<int>(p);
  }
}

void PairList::renumber(const std::vector<int>& new_index) {
  const std::size_t n = new_index.size();
  // The old list as (new_i, new_j, history) with new_i < new_j (the spring of i relative
  // to j changes sign when they swap), sorted.
  struct Entry { int a, b; ContactHistory h; };
  std::vector<Entry> entries;
  for (std::size_t oi = 0; oi + 1 < offset.size(); ++oi)
    for (int p = offset[oi]; p < offset[oi + 1]; ++p) {
      const ContactHistory& h = history[p];
      if (h.tangential_m.isZero(0) && h.tangential_energy_j == 0) continue;
      int a = new_index[oi], b = new_index[j[p]];
      ContactHistory hh = h;
      if (a > b) { std::swap(a, b); hh.tangential_m = -hh.tangential_m; }
      entries.push_back({a, b, hh});
    }
  std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  offset.assign(n + 1, 0);
  j.clear();
  history.clear();
  for (const Entry& e : entries) ++offset[e.a + 1];
  for (std::size_t i = 0; i < n; ++i) offset[i + 1] += offset[i];
  for (const Entry& e : entries) { j.push_back(e.b); history.push_back(e.h); }
}

}  // namespace pdrig::sim::dem
