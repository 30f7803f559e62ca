// Contact-law registry: one row per model; JSON picks a model by name.
#include <array>

#include "sim/dem/contact/contact_law.hpp"

namespace pdrig::sim::dem {

std::unique_ptr<ContactLaw> make_hertz_mindlin(const config::Params& params);
std::unique_ptr<ContactLaw> make_linear_spring_dashpot(const config::Params& params);

namespace {
struct Row {
  const char* name;
  std::unique_ptr<ContactLaw> (*make)(const config::Params&);
};
constexpr std::array kRegistry{
    Row{"hertz_mindlin", &make_hertz_mindlin},
    Row{"linear_spring_dashpot", &make_linear_spring_dashpot},
};
}  // namespace

std::unique_ptr<ContactLaw> make_contact_law(const std::string& name, const config::Params& params) {
  for (const Row& r : kRegistry)
    if (name == r.name) return r.make(params);
  throw config::ConfigError(params.origin() + ": contact model '" + name + "' is unknown (known: " +
                            contact_law_names() + ")");
}

std::string contact_law_names() {
  std::string s;
  for (const Row& r : kRegistry) s += (s.empty() ? "" : ", ") + std::string(r.name);
  return s;
}

}  // namespace pdrig::sim::dem
