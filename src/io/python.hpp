#pragma once
// Plots come from Python with matplotlib (and h5py). A missing Python or plotting library is a
// warning, never a failed run: the data files are complete without the pictures.
#include <string>
#include <vector>

namespace claydem::io {

// Runs `script` (its text, fed on standard input) with the first Python that imports the
// modules: $CLAYDEM_PYTHON when set, else /usr/bin/python3 or python3. Returns false after a warning when none
// does or the script fails.
bool run_python_plot(const std::string& script, const std::vector<std::string>& args,
                     const std::string& modules = "matplotlib");

}  // namespace claydem::io
