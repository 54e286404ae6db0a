#include "io/python.hpp"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>

namespace claydem::io {

bool run_python_plot(const std::string& script, const std::vector<std::string>& args,
                     const std::string& modules) {
  // $CLAYDEM_PYTHON, when set, is the only one tried.
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("CLAYDEM_PYTHON")) {
    candidates.emplace_back(env);
  } else {
    candidates = {"/usr/bin/python3", "python3"};
  }
  for (const auto& py : candidates) {
    if (std::system(fmt::format("{} -c 'import {}' >/dev/null 2>&1", py, modules).c_str()) != 0)
      continue;
    std::string cmd = py + " -";
    for (const auto& a : args) {
      std::string quoted = "'";
      for (char c : a) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
      cmd += " " + quoted + "'";
    }
    FILE* pipe = popen(cmd.c_str(), "w");
    if (!pipe) break;
    std::fputs(script.c_str(), pipe);
    if (pclose(pipe) == 0) return true;
    fmt::print(stderr,
               "claydem: warning: the plotting script failed; the data files are complete\n");
    return false;
  }
  fmt::print(stderr,
             "claydem: warning: no Python with {} found (install python3-matplotlib and "
             "python3-h5py, or set CLAYDEM_PYTHON); skipping the plots\n",
             modules);
  return false;
}

}  // namespace claydem::io
