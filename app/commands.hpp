#pragma once
// The subcommand table. Each command lives in its own app/cmd_<name>.cpp and only
// parses options, loads configuration, connects library objects and runs.

#include <vector>

namespace pdrig::app {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  // argv[0] is the command name
};

const std::vector<Command>& commands();

}  // namespace pdrig::app
