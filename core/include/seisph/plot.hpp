// Figures: particle scatter pictures and line plots, drawn with Cairo (antialiased, DejaVu Sans)
// and written as PNG and PDF, so that the simulator writes publication figures from inside a
// run without Python or a plotting stack on the cluster node.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace seisph::plot {

struct Rgb {
    std::uint8_t r = 0, g = 0, b = 0;
    friend bool operator==(const Rgb&, const Rgb&) = default;
};

// Perceptually uniform (matplotlib's viridis, 256 levels). t is clamped to [0,1]:
// t = 0 -> {68,1,84} (dark purple), t = 1 -> {253,231,37} (yellow). NaN -> {128,128,128}.
Rgb colormap_viridis(double t);
inline constexpr Rgb kNanColour{128, 128, 128};

// Tick positions k*step with step in {1,2,5}*10^n, all inside [lo,hi] (order of the arguments
// does not matter), at most max_ticks of them (rarely one more, never zero: on awkward
// ranges with a small max_ticks the next coarser step can hold none). lo == hi gives {lo};
// non-finite bounds give {}.
std::vector<double> nice_ticks(double lo, double hi, int max_ticks = 7);

// Ticks for a log axis over [lo,hi] (both > 0): whole decades when at least two fit (every
// k-th decade when there are more than max_ticks), else 1-2-5 values, else linear nice ticks.
std::vector<double> log_ticks(double lo, double hi, int max_ticks = 8);

// Compact number text: "0", "0.5", "10", "-2.5", "1e-3", "2.5e6". step > 0 is the tick
// spacing and fixes the precision so neighbouring ticks stay distinct, scientific only where
// clearly shorter; step <= 0 gives 4 significant digits, scientific below 0.01 and from 1e6.
// Non-finite values print as "nan", "inf", "-inf". (Figures pick one style per axis.)
std::string format_number(double v, double step = 0.0);

// Default series palette (matplotlib "tab10"): distinct on white, in print and on screen.
Rgb palette(std::size_t i);

// Every figure is written twice: the PNG at `path` and the same figure as a PDF (vector
// lines and text, fonts embedded; the particle layer of a scatter of more than 200,000 points is
// an image inside it) at vector_path(path), "x.png" -> "x.pdf". Both are written to a temporary
// name and renamed, so a viewer never sees half a file.
std::string vector_path(const std::string& png_path);

// A polyline in world coordinates drawn over the particles of a scatter (e.g. a slip surface).
struct Overlay {
    std::string label;  // empty = not in the legend
    std::vector<double> x, y;
    Rgb colour = {214, 39, 40};
    double thickness = 3.0;  // pixels of the PNG
    bool dashed = false;
};

struct ScatterSpec {
    std::string title, field_label, x_label = "x (m)", y_label = "y (m)";
    int width = 1200, height = 800;
    // NaN = from the data (the builtin keeps <limits>/<cmath> out of this header).
    double vmin = __builtin_nan(""), vmax = __builtin_nan("");
    bool equal_aspect = true;  // physical geometry is never distorted unless asked for
    // World size of one marker (the particle spacing). 0 = estimated from the point density.
    // Squares of exactly the spacing tile a lattice without gaps; markers are at least 1 px.
    double marker_size_m = 0.0;
    bool disc_markers = false;  // discs instead of squares
    // Drawn over the markers, clipped to the plot box, listed in a legend at its top left.
    std::vector<Overlay> overlays;
    // Non-empty: value k (rounded, clamped) takes categories[k]'s colour and a legend of the
    // categories replaces the colour bar.
    std::vector<std::pair<std::string, Rgb>> categories;
};

// Particles coloured by value (viridis, clamped to [vmin,vmax]). Points with non-finite x/y
// (or |x|,|y| >= 1e150) are skipped; a non-finite value is drawn in kNanColour and counted
// under the colour bar. Arrays of unequal length are cut to the shortest. All figure functions
// throw std::invalid_argument for a bad width/height and std::runtime_error (naming the path)
// when the file cannot be written; bad data never throws.
void scatter_png(const std::string& path, std::span<const double> x, std::span<const double> y,
                 std::span<const double> value, const ScatterSpec& spec);
// As above, with grey points (e.g. boundary particles) drawn underneath the coloured ones.
void scatter_png(const std::string& path, std::span<const double> x, std::span<const double> y,
                 std::span<const double> value, std::span<const double> grey_x,
                 std::span<const double> grey_y, const ScatterSpec& spec);

struct Series {
    std::string label;  // empty = not in the legend
    std::vector<double> x, y;
    Rgb colour = {0, 0, 0};  // {0,0,0} = palette(index in its list); use {1,1,1} for black
    bool markers = false;
    /// Error bars: half-widths (same units as y), one per point; empty, or a non-finite or
    /// non-positive entry, = no bar. The y axis range includes y +- err.
    std::vector<double> err = {};
};

struct LineSpec {
    std::string title, x_label, y_label;
    int width = 1200, height = 700;
    bool log_x = false, log_y = false;  // non-positive values are skipped on a log axis
};

// Non-finite points (and non-positive ones on log axes) break the line instead of being joined.
// The x axis spans the data exactly, the y axis with 5% headroom; legend entries sit above.
void line_png(const std::string& path, const std::vector<Series>& series, const LineSpec& spec);

// Stacked panels sharing the x axis, one per (y label, series) entry; spec.y_label is unused
// and spec.log_y applies to every panel.
void panels_png(const std::string& path,
                const std::vector<std::pair<std::string, std::vector<Series>>>& panels,
                const LineSpec& spec);

}  // namespace seisph::plot
