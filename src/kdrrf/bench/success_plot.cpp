#include "kdrrf/bench/success_plot.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

#include <fmt/format.h>

#include "kdrrf/bench/suite.h"
#include "kdrrf/planners/planner_registry.h"
#include "kdrrf/tasks/task_registry.h"

namespace kdrrf::bench {
namespace {

size_t rank(const std::vector<std::string>& known, const std::string& name) {
  return static_cast<size_t>(std::find(known.begin(), known.end(), name) - known.begin());
}

// A tick spacing of 1, 2 or 5 times a power of ten giving about `ticks` intervals over [0, max].
double niceStep(double max, int ticks) {
  if (!(max > 0)) return 1;
  const double raw = max / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&') out += "&amp;";
    else if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

// Colour-blind-safe (Okabe-Ito), one per planner of the registry, in registry order.
const char* colour(size_t planner_rank) {
  static const char* colours[] = {"#0072B2", "#009E73", "#D55E00", "#CC79A7", "#E69F00", "#56B4E9", "#000000"};
  return colours[std::min<size_t>(planner_rank, std::size(colours) - 1)];
}

// Panel geometry (pixels).
constexpr double kPanelW = 380, kPanelH = 270;
constexpr double kLeft = 58, kRight = 16, kTop = 30, kBottom = 44;  // plot area inside a panel
constexpr double kLegendH = 34;

}  // namespace

std::vector<std::pair<double, double>> successCurve(const std::vector<TrialRecord>& group, double until) {
  std::vector<double> times;
  for (const TrialRecord& r : group)
    if (r.success_true) times.push_back(std::max(0.0, r.planning_time_s));
  std::sort(times.begin(), times.end());
  const double n = static_cast<double>(group.size());
  std::vector<std::pair<double, double>> out;
  if (group.empty()) return {{0, 0}, {until, 0}};
  size_t k = 0;
  while (k < times.size() && times[k] <= 0) ++k;
  out.push_back({0, k / n});
  while (k < times.size() && times[k] <= until) {
    const double t = times[k];
    const double before = out.back().second;
    while (k < times.size() && times[k] == t) ++k;
    out.push_back({t, before});  // the step: flat up to t, then up
    out.push_back({t, k / n});
  }
  out.push_back({until, out.back().second});
  return out;
}

std::string successPlotSvg(const std::vector<TrialRecord>& records) {
  // Panels and their planners' trials, in suite / task / planner registry order.
  using PanelKey = std::tuple<size_t, std::string, size_t, std::string>;
  std::map<PanelKey, std::map<std::pair<size_t, std::string>, std::vector<TrialRecord>>> panels;
  std::map<std::pair<size_t, std::string>, bool> planners;
  for (const TrialRecord& r : records) {
    const std::pair<size_t, std::string> p{rank(plannerNames(), r.planner), r.planner};
    panels[{rank(suiteNames(), r.suite), r.suite, rank(taskTypes(), r.task), r.task}][p].push_back(r);
    planners[p] = true;
  }
  const int columns = panels.size() >= 2 ? 2 : 1;
  const int rows = std::max<int>(1, static_cast<int>((panels.size() + columns - 1) / columns));
  const double width = columns * kPanelW, height = kLegendH + rows * kPanelH;

  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\" "
      "font-family=\"sans-serif\" font-size=\"11\">\n"
      "<title>Success rate against planning-time budget</title>\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
      width, height);

  // Legend: one entry per planner, across the top.
  double x = 12;
  for (const auto& [p, unused] : planners) {
    (void)unused;
    svg += fmt::format(
        "<line x1=\"{:.1f}\" y1=\"17\" x2=\"{:.1f}\" y2=\"17\" stroke=\"{}\" stroke-width=\"2.5\"/>"
        "<text x=\"{:.1f}\" y=\"21\">{}</text>\n",
        x, x + 24, colour(p.first), x + 30, escape(p.second));
    x += 40 + 7.0 * p.second.size();
  }

  int index = 0;
  for (const auto& [key, by_planner] : panels) {
    const double ox = (index % columns) * kPanelW, oy = kLegendH + (index / columns) * kPanelH;
    ++index;
    const double x0 = ox + kLeft, x1 = ox + kPanelW - kRight, y0 = oy + kTop, y1 = oy + kPanelH - kBottom;
    double budget = 0;
    size_t trials = 0;
    for (const auto& [p, group] : by_planner) {
      trials = std::max(trials, group.size());
      for (const TrialRecord& r : group) budget = std::max({budget, r.budget_s, r.planning_time_s});
    }
    if (!(budget > 0)) budget = 1;
    const auto px = [&](double t) { return x0 + (x1 - x0) * t / budget; };
    const auto py = [&](double f) { return y1 - (y1 - y0) * f; };

    svg += fmt::format("<g>\n<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\" font-size=\"12\" "
                       "font-weight=\"bold\">{} / {} (n = {})</text>\n",
                       (x0 + x1) / 2, oy + 18, escape(std::get<1>(key)), escape(std::get<3>(key)), trials);
    // Grid, ticks and tick labels.
    for (int k = 0; k <= 4; ++k) {
      const double f = k / 4.0;
      svg += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{2:.1f}\" y2=\"{1:.1f}\" stroke=\"#dddddd\"/>"
          "<line x1=\"{3:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{1:.1f}\" stroke=\"black\"/>"
          "<text x=\"{4:.1f}\" y=\"{5:.1f}\" text-anchor=\"end\">{6}%</text>\n",
          x0, py(f), x1, x0 - 4, x0 - 6, py(f) + 4, k * 25);
    }
    const double step = niceStep(budget, 5);
    for (int k = 0; k * step <= budget * (1 + 1e-9); ++k) {
      const double t = k * step;
      svg += fmt::format(
          "<line x1=\"{0:.1f}\" y1=\"{1:.1f}\" x2=\"{0:.1f}\" y2=\"{2:.1f}\" stroke=\"#dddddd\"/>"
          "<line x1=\"{0:.1f}\" y1=\"{2:.1f}\" x2=\"{0:.1f}\" y2=\"{3:.1f}\" stroke=\"black\"/>"
          "<text x=\"{0:.1f}\" y=\"{4:.1f}\" text-anchor=\"middle\">{5:g}</text>\n",
          px(t), y0, y1, y1 + 4, y1 + 16, t);
    }
    // Axes and their labels.
    svg += fmt::format(
        "<polyline points=\"{0:.1f},{1:.1f} {0:.1f},{2:.1f} {3:.1f},{2:.1f}\" fill=\"none\" stroke=\"black\"/>\n"
        "<text x=\"{4:.1f}\" y=\"{5:.1f}\" text-anchor=\"middle\">planning-time budget (s)</text>\n"
        "<text x=\"{6:.1f}\" y=\"{7:.1f}\" text-anchor=\"middle\" transform=\"rotate(-90 {6:.1f} {7:.1f})\">"
        "success rate</text>\n",
        x0, y0, y1, x1, (x0 + x1) / 2, y1 + 34, ox + 14, (y0 + y1) / 2);
    // One step line per planner.
    for (const auto& [p, group] : by_planner) {
      std::string points;
      for (const auto& [t, f] : successCurve(group, budget)) points += fmt::format("{:.1f},{:.1f} ", px(t), py(f));
      points.pop_back();
      svg += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"><title>{}</title>"
                         "</polyline>\n",
                         points, colour(p.first), escape(p.second));
    }
    svg += "</g>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace kdrrf::bench
