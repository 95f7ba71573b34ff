#include "ofbtune_cli/gnuplot.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#include "ofbtune/error.h"

namespace ofbtune {

bool GnuplotAvailable() { return std::system("command -v gnuplot > /dev/null 2>&1") == 0; }

void RunGnuplot(const std::string& script, const std::string& output_png, int width, int height) {
  if (!GnuplotAvailable())
    throw InputError("cannot draw '" + output_png + "': gnuplot is not installed (sudo apt-get install gnuplot-nox, "
                     "or run ./scripts/install-deps.sh)");
  std::string temp = output_png + ".tmp." + std::to_string(::getpid()) + ".png";
  FILE* pipe = ::popen("gnuplot 2>&1", "w");
  if (!pipe) throw InputError("cannot start gnuplot");
  std::fprintf(pipe, "set terminal pngcairo size %d,%d noenhanced\nset output '%s'\n%s\nunset output\n", width, height,
               temp.c_str(), script.c_str());
  int status = ::pclose(pipe);
  if (status != 0) {
    std::remove(temp.c_str());
    throw InputError("gnuplot failed to draw '" + output_png + "' (exit status " + std::to_string(status) + ")");
  }
  if (std::rename(temp.c_str(), output_png.c_str()) != 0) {
    std::remove(temp.c_str());
    throw InputError("cannot write '" + output_png + "'");
  }
}

}  // namespace ofbtune
