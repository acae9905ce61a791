// Figures of the run report, drawn by gnuplot (Debian package gnuplot-nox) through its SVG
// terminal: a figure is a grid of panels, each with data series, written as one gnuplot
// script with inline data blocks and run as a subprocess. The SVG is returned as text so
// that the report can inline it in HTML and also write it beside the Markdown.
//
// Series are told apart without colour: each style index has its own dash type and point type
// (points are drawn sparsely along the line), and the colours come from a palette that stays
// distinct for colour-blind readers and in greyscale print.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace quadtune::report {

/// How a series is drawn.
enum class SeriesKind {
  kLine,       ///< Line with sparse markers; style picks colour, dash and marker.
  kReference,  ///< Black dotted line without markers: a reference or desired signal.
  kLimit,      ///< Black dash-dot line: a limit (e.g. w_max^2).
  kPoints,     ///< Markers only (scatter).
  kSteps,      ///< Black step line without markers (running best).
  kBand,       ///< Filled band between y (lower) and y2 (upper): the envelope of a fast signal.
  kThinLine,   ///< Thin line without markers: one of many (parallel coordinates); a non-finite
               ///< x ends one polyline and starts the next.
};

struct Series {
  std::string title;  ///< Legend entry (literal text, no gnuplot markup); empty: no entry.
  std::vector<double> x, y;
  SeriesKind kind = SeriesKind::kLine;
  int style = 0;      ///< Index into the palette / dash / marker tables (kLine, kPoints, kSteps).
  std::vector<double> y2;  ///< kBand only: the upper edge (y is the lower), one per x.
};

struct Panel {
  std::string title;   ///< gnuplot enhanced text (x_1 is a subscript).
  std::string xlabel;  ///< With the unit, e.g. "t [s]".
  std::string ylabel;
  std::vector<Series> series;
  bool equal_axes = false;  ///< One metre is as long on both axes (trajectory projections).
  bool log_y = false;
  bool log_x = false;
  std::optional<double> xmin, xmax;
  std::optional<double> ymin, ymax;  ///< A fixed y range (e.g. so that a spike does not set it).
  std::vector<std::string> xtics;    ///< Named x tics at 0, 1, ... (parallel coordinates, goals).
};

struct FigureSpec {
  std::string id;     ///< File stem: figures/<id>.svg.
  std::string title;  ///< Caption title (plain text).
  std::string caption;
  int rows = 1, cols = 1;
  int width = 900, height = 600;  ///< SVG viewBox [px]; the page scales it.
  std::vector<Panel> panels;      ///< Row-major, at most rows * cols.
};

/// Where gnuplot is: `program` if it contains a '/', else the first match on PATH. Empty if
/// not found.
[[nodiscard]] std::string FindProgram(const std::string& program);

/// The gnuplot script for a figure (data inline); `output` is the SVG path it writes.
[[nodiscard]] std::string GnuplotScript(const FigureSpec& figure, const std::string& output);

/// Runs gnuplot (`gnuplot_path`, from FindProgram) on the figure and returns its SVG, without
/// the XML prolog, and with every id prefixed by the figure id so that several SVGs can share
/// one HTML page. Throws InputError when gnuplot fails (its messages are included).
[[nodiscard]] std::string RenderFigureSvg(const FigureSpec& figure, const std::string& gnuplot_path);

/// The envelope of (x, y) over `columns` equal slices of its x range: each slice's minimum and
/// maximum, at the slice's centre, as a kBand series. Non-finite points are dropped; slices
/// without a point are left out.
[[nodiscard]] Series Envelope(const std::vector<double>& x, const std::vector<double>& y,
                              std::size_t columns, std::string title, int style);

/// Whether a line through (x, y) drawn `columns` pixels wide would be a solid blob: it turns
/// (changes direction) more often than once per four columns, so its oscillations cannot be
/// seen one by one and only their envelope is readable.
[[nodiscard]] bool TooFastToDraw(const std::vector<double>& y, std::size_t columns);

/// Keeps at most about `max_points` points of (x, y), preserving the envelope: each bucket of
/// consecutive samples keeps its first, minimum and maximum points (in time order). Non-finite
/// points are dropped.
void Decimate(std::vector<double>* x, std::vector<double>* y, std::size_t max_points);

}  // namespace quadtune::report
