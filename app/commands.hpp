#pragma once
// The subcommand table. Each command lives in its own app/cmd_<name>.cpp, which
// registers itself with a file-scope `const Registration`, so adding a command
// touches no shared file. A command only parses options, loads configuration,
// connects library objects and runs.

#include <vector>

namespace pdrig::app {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);  // argv[0] is the command name
};

/// All registered commands, sorted by name.
const std::vector<Command>& commands();

/// `static const Registration reg{{"analyze", "summary", &run_analyze}};`
struct Registration {
  explicit Registration(Command c);
};

}  // namespace pdrig::app
