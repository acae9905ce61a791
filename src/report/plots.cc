#include "report/plots.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "common/errors.h"

extern char** environ;

namespace quadtune::report {

namespace fs = std::filesystem;

namespace {

// Okabe-Ito colours (distinct for colour-blind readers); dash types and markers differ too, so
// that the lines stay apart in greyscale.
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                    "#E69F00", "#56B4E9", "#000000"};
constexpr const char* kDashes[] = {"1", "2", "4", "5", "(8,4,2,4,2,4)", "3", "(2,6)"};
constexpr int kMarkers[] = {7, 5, 9, 13, 11, 1, 2};  // filled circle, square, triangle, ...
constexpr int kStyles = 7;

std::string Quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + "\"";
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", v);
  return buf;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A temporary directory removed on destruction.
class ScratchDir {
 public:
  ScratchDir() {
    std::string tmpl = (fs::temp_directory_path() / "quadtune_plot_XXXXXX").string();
    if (::mkdtemp(tmpl.data()) == nullptr) {
      throw InputError("report: cannot create a temporary directory for gnuplot in " +
                       fs::temp_directory_path().string());
    }
    path_ = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// Runs `program script` with stdout and stderr to `log`; returns the exit status or -1.
int Run(const std::string& program, const std::string& script, const std::string& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<std::string> args = {program, script};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

/// Prefixes every id of the SVG (and every reference to it) by `prefix`.
std::string PrefixIds(std::string svg, const std::string& prefix) {
  std::set<std::string> ids;
  for (const char* open : {"id='", "id=\""}) {
    const char close = open[3];
    for (std::size_t pos = svg.find(open); pos != std::string::npos; pos = svg.find(open, pos + 1)) {
      const std::size_t start = pos + 4;
      const std::size_t end = svg.find(close, start);
      if (end == std::string::npos) break;
      ids.insert(svg.substr(start, end - start));
    }
  }
  auto replace_all = [&svg](const std::string& from, const std::string& to) {
    for (std::size_t pos = svg.find(from); pos != std::string::npos;
         pos = svg.find(from, pos + to.size())) {
      svg.replace(pos, from.size(), to);
    }
  };
  for (const std::string& id : ids) {
    for (const char* q : {"'", "\""}) {
      replace_all(std::string("id=") + q + id + q, std::string("id=") + q + prefix + id + q);
      replace_all("#" + id + q, "#" + prefix + id + q);
    }
    replace_all("#" + id + ")", "#" + prefix + id + ")");
  }
  return svg;
}

/// Whether a series has a point gnuplot can draw (finite, magnitude at most 1e300).
bool HasDrawablePoint(const Series& sr) {
  for (std::size_t i = 0; i < sr.x.size() && i < sr.y.size(); ++i) {
    if (std::isfinite(sr.x[i]) && std::isfinite(sr.y[i]) && std::abs(sr.x[i]) <= 1e300 && std::abs(sr.y[i]) <= 1e300) {
      return true;
    }
  }
  return false;
}

}  // namespace

std::string FindProgram(const std::string& program) {
  if (program.find('/') != std::string::npos) {
    return ::access(program.c_str(), X_OK) == 0 ? program : "";
  }
  const char* path = std::getenv("PATH");
  std::string dirs = path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin";
  std::stringstream ss(dirs);
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    if (dir.empty()) continue;
    const std::string candidate = (fs::path(dir) / program).string();
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
  }
  return "";
}

void Decimate(std::vector<double>* x, std::vector<double>* y, std::size_t max_points) {
  std::vector<double> xs, ys;
  for (std::size_t i = 0; i < x->size() && i < y->size(); ++i) {
    if (std::isfinite((*x)[i]) && std::isfinite((*y)[i])) {
      xs.push_back((*x)[i]);
      ys.push_back((*y)[i]);
    }
  }
  if (max_points >= 3 && xs.size() > max_points) {
    const std::size_t buckets = max_points / 3;
    const std::size_t n = xs.size();
    std::vector<double> xo, yo;
    for (std::size_t b = 0; b < buckets; ++b) {
      const std::size_t lo = b * n / buckets, hi = (b + 1) * n / buckets;
      if (lo >= hi) continue;
      std::size_t imin = lo, imax = lo;
      for (std::size_t i = lo; i < hi; ++i) {
        if (ys[i] < ys[imin]) imin = i;
        if (ys[i] > ys[imax]) imax = i;
      }
      std::vector<std::size_t> keep = {lo, imin, imax};
      std::sort(keep.begin(), keep.end());
      keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
      for (std::size_t i : keep) {
        xo.push_back(xs[i]);
        yo.push_back(ys[i]);
      }
    }
    xo.push_back(xs.back());
    yo.push_back(ys.back());
    xs.swap(xo);
    ys.swap(yo);
  }
  x->swap(xs);
  y->swap(ys);
}

Series Envelope(const std::vector<double>& x, const std::vector<double>& y, std::size_t columns,
                std::string title, int style) {
  Series band;
  band.title = std::move(title);
  band.kind = SeriesKind::kBand;
  band.style = style;
  double x0 = INFINITY, x1 = -INFINITY;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    x0 = std::min(x0, x[i]);
    x1 = std::max(x1, x[i]);
  }
  if (!(x0 <= x1) || columns == 0) return band;
  std::vector<double> lo(columns, INFINITY), hi(columns, -INFINITY);
  const double width = x1 > x0 ? (x1 - x0) / static_cast<double>(columns) : 1.0;
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) continue;
    const auto c = std::min<std::size_t>(columns - 1, static_cast<std::size_t>((x[i] - x0) / width));
    lo[c] = std::min(lo[c], y[i]);
    hi[c] = std::max(hi[c], y[i]);
  }
  for (std::size_t c = 0; c < columns; ++c) {
    if (lo[c] > hi[c]) continue;
    band.x.push_back(x0 + (static_cast<double>(c) + 0.5) * width);
    band.y.push_back(lo[c]);
    band.y2.push_back(hi[c]);
  }
  return band;
}

bool TooFastToDraw(const std::vector<double>& y, std::size_t columns) {
  std::size_t turns = 0;
  int last = 0;  // sign of the last non-zero step
  for (std::size_t i = 1; i < y.size(); ++i) {
    const double d = y[i] - y[i - 1];
    if (!std::isfinite(d) || d == 0.0) continue;
    const int sign = d > 0.0 ? 1 : -1;
    if (last != 0 && sign != last) ++turns;
    last = sign;
  }
  return 4 * turns > columns;
}

std::string GnuplotScript(const FigureSpec& f, const std::string& output) {
  std::ostringstream s;
  s << "# quadtune report figure " << f.id << "\n"
    << "set terminal svg size " << f.width << "," << f.height
    << " dynamic enhanced font \"DejaVu Sans,12\" fontscale 1.0 linewidth 1.2 background rgb "
       "\"white\"\n"
    << "set output " << Quote(output) << "\n"
    << "set encoding utf8\n"
    << "set datafile missing \"NaN\"\n";
  // Data blocks first: one per series.
  int block = 0;
  for (const Panel& p : f.panels) {
    for (const Series& sr : p.series) {
      s << "$d" << block++ << " << EOD\n";
      for (std::size_t i = 0; i < sr.x.size() && i < sr.y.size(); ++i) {
        if (sr.kind == SeriesKind::kThinLine && !std::isfinite(sr.x[i])) {
          s << "\n";  // a blank line ends one polyline of the series
          continue;
        }
        // gnuplot reads a magnitude above about 9e307 as undefined: such a point is left out.
        const auto drawable = [](double v) { return std::isfinite(v) && std::abs(v) <= 1e300; };
        if (!drawable(sr.x[i]) || !drawable(sr.y[i]) ||
            (sr.kind == SeriesKind::kBand && i < sr.y2.size() && !drawable(sr.y2[i]))) {
          continue;
        }
        s << Number(sr.x[i]) << " " << Number(sr.y[i]);
        if (sr.kind == SeriesKind::kBand) s << " " << Number(i < sr.y2.size() ? sr.y2[i] : sr.y[i]);
        s << "\n";
      }
      s << "EOD\n";
    }
  }
  s << "set grid lc rgb \"#d0d0d0\" lw 0.6\n"
    << "set border lw 0.8\n"
    << "set key opaque box lc rgb \"#a0a0a0\" samplen 3 spacing 1.1 font \",10\"\n"
    << "set tics font \",10\"\n"
    << "set format y \"%g\"\n"
    << "set format x \"%g\"\n";
  const bool grid = f.rows * f.cols > 1;
  // Legends never cover the data. One panel: the key stands right of the plot. A grid: its
  // panels show the same signals, so one key, drawn by the first panel, stands in a row of its
  // own above the grid; a later panel lists only the series the first has not (in its own key,
  // outside right, for which the grid keeps room).
  std::set<std::string> keyed;
  bool later_keys = false;
  for (std::size_t i = 0; i < f.panels.size(); ++i) {
    for (const Series& sr : f.panels[i].series) {
      if (sr.title.empty() || !HasDrawablePoint(sr)) continue;
      if (i == 0) keyed.insert(sr.title);
      else if (!keyed.count(sr.title)) later_keys = true;
    }
  }
  // The grid's key rows: as many entries side by side as fit the width of a panel (gnuplot
  // lays a key out within its panel; an entry is about 6 px per character of font 10 plus the
  // sample line), and as many rows as they need.
  std::size_t longest = 0;
  for (const std::string& t : keyed) longest = std::max(longest, t.size());
  const int key_entries = static_cast<int>(keyed.size());
  const double panel_width = (f.width - 95.0 * f.cols) / std::max(1, f.cols);
  const int fit = static_cast<int>(panel_width / (6.0 * static_cast<double>(longest) + 70.0));
  const int key_cols = std::clamp(fit, 1, std::max(1, key_entries));
  const int key_rows = key_entries == 0 ? 0 : (key_entries + key_cols - 1) / key_cols;
  if (grid) {
    // Margins in pixels of the viewBox, so that tick labels, axis labels, panel titles and the
    // key row never overlap whatever the grid.
    const double w = f.width, h = f.height;
    const double right = later_keys ? 150.0 : 20.0;
    const double top = 44.0 + 18.0 * key_rows;
    s << "set multiplot layout " << f.rows << "," << f.cols << " margins " << Number(75.0 / w)
      << "," << Number(1.0 - right / w) << "," << Number(48.0 / h) << "," << Number(1.0 - top / h)
      << " spacing " << Number((95.0 + (later_keys ? right : 0.0)) / w) << "," << Number(88.0 / h) << "\n";
  }
  block = 0;
  for (std::size_t pi = 0; pi < f.panels.size(); ++pi) {
    const Panel& p = f.panels[pi];
    if (!grid) {
      s << "set key outside right top vertical Left reverse\n";
    } else if (pi == 0) {
      s << "set key at screen 0.5, screen " << Number(1.0 - 4.0 / f.height)
        << " center top vertical maxrows " << std::max(1, key_rows) << "\n";
    } else {
      const bool own = std::any_of(p.series.begin(), p.series.end(), [&](const Series& sr) {
        return !sr.title.empty() && !keyed.count(sr.title);
      });
      s << (own ? "set key outside right top vertical Left reverse\n" : "unset key\n");
    }
    s << "set title " << Quote(p.title) << " font \",12\"\n"
      << "set xlabel " << Quote(p.xlabel) << " offset 0,0.4\n"
      << "set ylabel " << Quote(p.ylabel) << " offset 1,0\n";
    s << (p.equal_axes ? "set size ratio -1\n" : "set size noratio\n");
    s << (p.log_y ? "set logscale y\n" : "unset logscale y\n");
    s << (p.log_x ? "set logscale x\n" : "unset logscale x\n");
    s << "set xrange [" << (p.xmin ? Number(*p.xmin) : "*") << ":"
      << (p.xmax ? Number(*p.xmax) : "*") << "]\n";
    s << "set yrange [" << (p.ymin ? Number(*p.ymin) : "*") << ":"
      << (p.ymax ? Number(*p.ymax) : "*") << "]\n";
    if (p.xtics.empty()) {
      s << "set xtics autofreq\n";
    } else {
      s << "set xtics (";
      for (std::size_t i = 0; i < p.xtics.size(); ++i) s << (i ? ", " : "") << Quote(p.xtics[i]) << " " << i;
      s << ") rotate by -30 noenhanced\n";
    }
    // A series without points (a column the trace lacks) is left out: gnuplot refuses to plot
    // an empty block. A panel with none says so.
    if (std::none_of(p.series.begin(), p.series.end(), [](const Series& sr) { return HasDrawablePoint(sr); })) {
      block += static_cast<int>(p.series.size());
      s << "unset logscale x\nunset logscale y\nset xrange [*:*]\nset yrange [*:*]\nunset key\n"
        << "set label 1 \"no data\" at graph 0.5, graph 0.5 center\n"
        << "plot [0:1] [0:1] NaN notitle\n"
        << "unset label 1\n";
      continue;
    }
    s << "plot ";
    bool first_plotted = true;
    for (std::size_t k = 0; k < p.series.size(); ++k) {
      const Series& sr = p.series[k];
      if (!HasDrawablePoint(sr)) {
        ++block;
        continue;
      }
      const int st = ((sr.style % kStyles) + kStyles) % kStyles;
      const std::size_t n = std::max<std::size_t>(sr.x.size(), 1);
      const std::size_t interval = std::max<std::size_t>(1, n / 8);
      if (!first_plotted) s << ", \\\n     ";
      first_plotted = false;
      s << "$d" << block++ << (sr.kind == SeriesKind::kBand ? " using 1:2:3 " : " using 1:2 ");
      switch (sr.kind) {
        case SeriesKind::kLine:
          s << "with linespoints lw 1.6 dt " << kDashes[st] << " pt " << kMarkers[st]
            << " ps 0.7 pi " << interval << " lc rgb \"" << kColours[st] << "\"";
          break;
        case SeriesKind::kReference:
          s << "with lines lw 1.4 dt (3,3) lc rgb \"#000000\"";
          break;
        case SeriesKind::kLimit:
          s << "with lines lw 1.2 dt (10,4,2,4) lc rgb \"#555555\"";
          break;
        case SeriesKind::kPoints:
          s << "with points pt " << kMarkers[st] << " ps 0.9 lc rgb \"" << kColours[st] << "\"";
          break;
        case SeriesKind::kSteps:
          s << "with steps lw 1.4 dt 1 lc rgb \"#000000\"";
          break;
        case SeriesKind::kBand:
          s << "with filledcurves fs transparent solid 0.45 noborder lc rgb \"" << kColours[st] << "\"";
          break;
        case SeriesKind::kThinLine:
          s << "with lines lw 0.8 lc rgb \"" << kColours[st] << "\"";
          break;
      }
      // A title is listed once per figure (grid panels share the first panel's key).
      if (!sr.title.empty() && (!grid || pi == 0 || !keyed.count(sr.title))) {
        s << " title " << Quote(sr.title) << " noenhanced";
      } else {
        s << " notitle";
      }
    }
    s << "\n";
  }
  if (f.rows * f.cols > 1) s << "unset multiplot\n";
  s << "set output\n";
  return s.str();
}

std::string RenderFigureSvg(const FigureSpec& figure, const std::string& gnuplot_path) {
  ScratchDir dir;
  const std::string script = (dir.path() / "figure.gp").string();
  const std::string svg_path = (dir.path() / "figure.svg").string();
  const std::string log = (dir.path() / "gnuplot.log").string();
  {
    std::ofstream out(script, std::ios::binary);
    out << GnuplotScript(figure, svg_path);
    if (!out) throw InputError("report: cannot write the gnuplot script " + script);
  }
  const int rc = Run(gnuplot_path, script, log);
  std::string svg = ReadFile(svg_path);
  if (rc != 0 || svg.find("</svg>") == std::string::npos) {
    std::string messages = ReadFile(log);
    if (messages.size() > 2000) messages = messages.substr(0, 2000) + "...";
    throw InputError("report: gnuplot (" + gnuplot_path + ") failed on figure '" + figure.id +
                     "' (exit status " + std::to_string(rc) + "):\n" + messages);
  }
  // Drop the XML prolog; keep the <svg> element.
  const std::size_t start = svg.find("<svg");
  if (start != std::string::npos) svg = svg.substr(start);
  return PrefixIds(svg, figure.id + "-");
}

}  // namespace quadtune::report
