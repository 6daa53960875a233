// Placeholder until the server lands (issue 5): says so plainly instead of pretending.
#include "daemon/serve.h"

#include <cstdio>

namespace armmon::daemon {

int run_serve(const std::vector<std::string>&, const ShellOptions&) {
  std::fputs("armmon: serve is not built yet\n", stderr);
  return 1;
}

int run_client(const std::vector<std::string>&) {
  std::fputs("armmon: client is not built yet\n", stderr);
  return 1;
}

int run_remote_repl(const std::string&) {
  std::fputs("armmon: repl --connect is not built yet\n", stderr);
  return 1;
}

}  // namespace armmon::daemon
