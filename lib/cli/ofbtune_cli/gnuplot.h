#pragma once
// Plots through gnuplot (Debian package gnuplot-nox). The PNG is written to a temporary file and
// renamed, so a failed plot leaves nothing half-written.
#include <string>

namespace ofbtune {

/// True if a `gnuplot` executable is on PATH.
bool GnuplotAvailable();

/// Runs `script` (gnuplot commands that plot to the terminal already set up: the script must not
/// set the output) and writes a PNG of width x height pixels to output_png. Throws InputError if
/// gnuplot is missing (with the package to install) or fails.
void RunGnuplot(const std::string& script, const std::string& output_png, int width = 1000, int height = 900);

}  // namespace ofbtune
