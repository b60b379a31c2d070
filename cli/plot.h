// cli/plot.h — running gnuplot on a script written into a result directory.
//
// Plots are a convenience: a missing or failing gnuplot is a warning on
// stderr and no PNG, never a failed job. The script and its data stay in the
// result directory, so `cd DIR && gnuplot simulate.gp` redraws the figure.
#ifndef STICKSLIP_CLI_PLOT_H_
#define STICKSLIP_CLI_PLOT_H_

#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "stickslip/trajectory.h"

namespace stickslip::cli {

// Writes `script` to dir/`name`.gp (WriteTextFile, which throws
// RuntimeError) and runs `gnuplot <name>.gp` with `dir` as working
// directory; gnuplot's output goes to dir/gnuplot.log (removed when empty).
// Returns true if gnuplot exited with status 0; otherwise writes one warning
// line to `warn`.
bool WriteAndRunGnuplot(const std::filesystem::path& dir, const std::string& name,
                        const std::string& script, std::ostream& warn);

// The opening of a time-axis figure with the stick episodes shaded behind
// every panel: the redraw comment, a pngcairo terminal 1800 x `height` px
// writing `name`.png, CSV input, x range [t0, t1], grid, margins, and one
// rectangle per stick episode that overlaps [t0, t1], for a plot about
// 1700 px wide: episodes narrower than a pixel are widened to one pixel so
// they stay visible, and ones closer than a pixel are merged, so that
// hundreds of episodes stay readable and the script stays small.
// `name`.gp is the script's own name.
void WriteShadedTimePlotHeader(std::ostream& gp, const std::string& name, int height,
                               double t0, double t1,
                               const std::vector<StickEpisode>& episodes);

// The opening of the script `name`.gp of a figure: the redraw comment and a
// pngcairo terminal `width` x `height` px, Sans font of `font` pt, writing
// `name`.png.
std::string GnuplotHeader(const std::string& name, int width, int height, int font);

// Escapes a string for a double-quoted gnuplot string literal.
std::string GnuplotQuote(const std::string& s);

}  // namespace stickslip::cli

#endif  // STICKSLIP_CLI_PLOT_H_
