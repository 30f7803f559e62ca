// pdrig: one executable, one small file per subcommand (app/cmd_*.cpp).
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "app/commands.hpp"
#include "config/version.hpp"

namespace {

void usage(std::ostream& os) {
  os << "usage: pdrig <command> [options]   (pdrig <command> --help for details)\n\n"
        "commands:\n";
  for (const auto& c : pdrig::app::commands()) os << "  " << c.name << std::string(10 - std::min<std::size_t>(9, std::strlen(c.name)), ' ') << c.summary << "\n";
  os << "\n" << pdrig::config::software_version << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    usage(std::cout);
    return argc < 2 ? 2 : 0;
  }
  if (std::strcmp(argv[1], "--version") == 0) {
    std::cout << pdrig::config::software_version << "\n";
    return 0;
  }
  for (const auto& c : pdrig::app::commands()) {
    if (argv[1] == std::string(c.name)) {
      try {
        return c.run(argc - 1, argv + 1);
      } catch (const std::exception& e) {
        std::cerr << "pdrig " << c.name << ": error: " << e.what() << "\n";
        return 1;
      }
    }
  }
  std::cerr << "pdrig: unknown command '" << argv[1] << "'\n\n";
  usage(std::cerr);
  return 2;
}
