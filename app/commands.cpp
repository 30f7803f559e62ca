#include "app/commands.hpp"

#include <algorithm>
#include <cstring>

namespace pdrig::app {

namespace {
// Function-local static: safe whatever the order of the other files' initialisers.
std::vector<Command>& table() {
  static std::vector<Command> t;
  return t;
}
}  // namespace

Registration::Registration(Command c) {
  auto& t = table();
  t.push_back(c);
  std::sort(t.begin(), t.end(),
            [](const Command& a, const Command& b) { return std::strcmp(a.name, b.name) < 0; });
}

const std::vector<Command>& commands() { return table(); }

}  // namespace pdrig::app
