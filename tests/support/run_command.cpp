#include <array>
#include <cstdio>
#include <sys/wait.h>

#include "tests/support/temp_dir.hpp"

namespace pdrig::test {

std::string run_command(const std::string& command, int* exit_code) {
  std::string out;
  FILE* p = popen(command.c_str(), "r");
  if (!p) {
    ADD_FAILURE() << "cannot run: " << command;
    return out;
  }
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int status = pclose(p);
  int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (exit_code)
    *exit_code = code;
  else if (code != 0)
    ADD_FAILURE() << "command failed (" << code << "): " << command << "\n" << out;
  return out;
}

}  // namespace pdrig::test
