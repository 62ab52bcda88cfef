// The one error style of every command line (ibrac, ibrac-decode): "ibrac: message" on stderr,
// one line, and exit code 1.
#pragma once

#include <cstdio>
#include <string>

namespace app {

inline int Fail(const std::string& message) {
  std::fprintf(stderr, "ibrac: %s\n", message.c_str());
  return 1;
}

}  // namespace app
