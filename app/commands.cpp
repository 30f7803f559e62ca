#include "app/commands.hpp"

namespace pdrig::app {

int run_analyze(int, char**);
int run_convert(int, char**);
int run_emulate(int, char**);

const std::vector<Command>& commands() {
  static const std::vector<Command> table = {
      {"analyze", "RMS, spectra and the filling-rate table of sessions or recorded files", &run_analyze},
      {"convert", "recorded files or a manifest -> one HDF5 session file", &run_convert},
      {"emulate", "write a synthetic bench session (sample data, demos)", &run_emulate},
  };
  return table;
}

}  // namespace pdrig::app
