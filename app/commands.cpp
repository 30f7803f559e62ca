#include "app/commands.hpp"

namespace pdrig::app {


const std::vector<Command>& commands() {
  static const std::vector<Command> table = {
  };
  return table;
}

}  // namespace pdrig::app
