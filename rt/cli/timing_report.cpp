#include "rt/cli/timing_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace microsim {
namespace {

constexpr double kLateUs = 1000.0;  // a tick over 1 ms late is a missed force update

std::string fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// "p50 1 · p99 22 · p99.9 512 · max 4210 µs · 14 > 1 ms"
std::string legend(const Histogram& h) {
  return "p50 " + fmt("%.0f", h.quantile(0.5)) + " · p99 " + fmt("%.0f", h.quantile(0.99)) + " · p99.9 " +
         fmt("%.0f", h.quantile(0.999)) + " · max " + fmt("%.0f", h.max()) + " µs · " +
         std::to_string(h.countAbove(kLateUs)) + " ticks > 1 ms";
}

// One plot area of the SVG: maps data to pixels and draws axes with ticks.
struct Panel {
  double x0, y0, w, h;  // pixels: left, top, width, height
  double px(double fx) const { return x0 + w * std::clamp(fx, 0.0, 1.0); }
  double py(double fy) const { return y0 + h * (1.0 - std::clamp(fy, 0.0, 1.0)); }
  void frame(std::ostream& f) const {
    f << "<rect x='" << x0 << "' y='" << y0 << "' width='" << w << "' height='" << h
      << "' fill='none' stroke='black'/>\n";
  }
  void xTick(std::ostream& f, double fx, const std::string& label) const {
    f << "<line x1='" << px(fx) << "' y1='" << y0 + h << "' x2='" << px(fx) << "' y2='" << y0 + h + 5 << "' stroke='black'/>\n"
      << "<line x1='" << px(fx) << "' y1='" << y0 << "' x2='" << px(fx) << "' y2='" << y0 + h << "' stroke='#eee'/>\n"
      << "<text x='" << px(fx) << "' y='" << y0 + h + 18 << "' text-anchor='middle'>" << label << "</text>\n";
  }
  void yTick(std::ostream& f, double fy, const std::string& label) const {
    f << "<line x1='" << x0 - 5 << "' y1='" << py(fy) << "' x2='" << x0 << "' y2='" << py(fy) << "' stroke='black'/>\n"
      << "<line x1='" << x0 << "' y1='" << py(fy) << "' x2='" << x0 + w << "' y2='" << py(fy) << "' stroke='#eee'/>\n"
      << "<text x='" << x0 - 8 << "' y='" << py(fy) + 4 << "' text-anchor='end'>" << label << "</text>\n";
  }
};

std::string polyline(const std::vector<std::pair<double, double>>& pts, const char* colour) {
  std::string s = "<polyline fill='none' stroke='" + std::string(colour) + "' stroke-width='2' points='";
  for (const auto& [x, y] : pts) s += fmt("%.1f", x) + "," + fmt("%.1f", y) + " ";
  return s + "'/>\n";
}

// Percentiles as HdrHistogram plots them: x = log10(1 / (1 - q)), so 90 % is 1, 99 % 2.
constexpr double kMaxNines = 5.0;  // to 99.999 %

}  // namespace

std::string periodErrorSummary(const Histogram& sys, const Histogram& base) {
  std::ostringstream s;
  auto row = [&](const char* name, const Histogram& h) {
    char b[160];
    std::snprintf(b, sizeof b, "  %-22s %7.0f %7.0f %7.0f %8.0f %12llu\n", name, h.quantile(0.5), h.quantile(0.99),
                  h.quantile(0.999), h.max(), (unsigned long long)h.countAbove(kLateUs));
    s << b;
  };
  s << "haptic period error [us]    p50     p99   p99.9      max   ticks > 1 ms\n";
  row("system", sys);
  row("baseline (bare loop)", base);
  if (base.quantile(0.999) > 0)
    s << "  p99.9 system / baseline: " << fmt("%.2f", sys.quantile(0.999) / base.quantile(0.999)) << "x\n";
  return s.str();
}

void writePeriodErrorSvg(const std::string& path, const Histogram& sys, const Histogram& base, const std::string& title) {
  constexpr int kW = 900, kH = 860;
  std::ostringstream f;
  f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << kH
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n"
    << "<text x='80' y='24' font-size='15'>" << title << "</text>\n"
    << "<text x='80' y='44' fill='#c22'>system: " << legend(sys) << "</text>\n"
    << "<text x='80' y='62' fill='#666'>baseline bare loop, same run: " << legend(base) << "</text>\n";

  // 1. Percentile distribution: period error (log, µs) against percentile (log of nines).
  const Panel p{80, 90, 780, 330};
  const double top_us = std::max({10.0, sys.max(), base.max()});
  const double decades = std::ceil(std::log10(top_us));  // 1 µs .. 10^decades µs
  auto fy = [&](double us) { return std::log10(std::max(us, 1.0)) / decades; };
  p.frame(f);
  const char* qlabel[] = {"0%", "90%", "99%", "99.9%", "99.99%", "99.999%"};
  for (int k = 0; k <= int(kMaxNines); ++k) p.xTick(f, k / kMaxNines, qlabel[k]);
  for (int d = 0; d <= int(decades); ++d) p.yTick(f, d / decades, d < 3 ? fmt("%.0f", std::pow(10.0, d)) : fmt("%.0f", std::pow(10.0, d - 3)) + "k");
  f << "<text x='" << p.x0 + p.w / 2 << "' y='" << p.y0 + p.h + 38 << "' text-anchor='middle'>percentile</text>\n"
    << "<text transform='translate(24," << p.y0 + p.h / 2 << ") rotate(-90)' text-anchor='middle'>period error [µs], log</text>\n";
  auto curve = [&](const Histogram& h) {
    std::vector<std::pair<double, double>> pts;
    for (int i = 0; i <= 100; ++i) {
      const double nines = kMaxNines * i / 100.0;
      const double q = 1.0 - std::pow(10.0, -nines);
      pts.push_back({p.px(nines / kMaxNines), p.py(fy(h.quantile(q)))});
    }
    return pts;
  };
  f << polyline(curve(base), "#888") << polyline(curve(sys), "#c22");
  for (const auto* h : {&base, &sys})  // the max, at the right edge
    f << "<circle cx='" << p.px(1.0) << "' cy='" << p.py(fy(h->max())) << "' r='4' fill='" << (h == &sys ? "#c22" : "#888")
      << "'><title>max " << fmt("%.0f", h->max()) << " µs</title></circle>\n";

  // 2. Histogram: ticks per bin (log) against period error (µs).
  const Panel q{80, 500, 780, 290};
  const double range = std::max(50.0, std::ceil(std::max(sys.quantile(0.9999), base.quantile(0.9999)) / 50.0) * 50.0);
  const int bins = 100;
  auto binned = [&](const Histogram& h) {
    std::vector<double> v(bins + 1, 0.0);  // the last: everything at or beyond `range`
    for (size_t b = 0; b < h.binCount(); ++b)
      v[std::min<size_t>(size_t(double(b) / range * bins), bins)] += double(h.bin(b));
    return v;
  };
  const std::vector<double> hs = binned(sys), hb = binned(base);
  const double peak = std::max(*std::max_element(hs.begin(), hs.end()), *std::max_element(hb.begin(), hb.end()));
  const double cdec = std::max(1.0, std::ceil(std::log10(std::max(peak, 1.0))));
  // The axis starts half a decade below 1, so that a bin of one tick stands off it.
  constexpr double kBelowOne = 0.5;
  auto fc = [&](double count) { return count > 0 ? (std::log10(count) + kBelowOne) / (cdec + kBelowOne) : 0.0; };
  q.frame(f);
  // Bar i covers [i, i + 1) * range / bins on an axis of bins + 1 bars.
  const double per_range = double(bins) / double(bins + 1);
  for (int i = 0; i <= 10; ++i)
    q.xTick(f, i / 10.0 * per_range, i < 10 ? fmt("%.0f", range * i / 10.0) : "≥ " + fmt("%.0f", range));
  for (int d = 0; d <= int(cdec); ++d) q.yTick(f, fc(std::pow(10.0, d)), fmt("%.0f", std::pow(10.0, d)));
  f << "<text x='" << q.x0 + q.w / 2 << "' y='" << q.y0 + q.h + 38
    << "' text-anchor='middle'>period error [µs] (the last bin holds every later tick)</text>\n"
    << "<text transform='translate(24," << q.y0 + q.h / 2 << ") rotate(-90)' text-anchor='middle'>ticks per bin, log</text>\n";
  auto bars = [&](const std::vector<double>& v) {
    std::vector<std::pair<double, double>> pts;
    for (int i = 0; i <= bins; ++i) {
      const double y = q.py(fc(v[size_t(i)]));
      pts.push_back({q.px(double(i) / (bins + 1)), y});
      pts.push_back({q.px(double(i + 1) / (bins + 1)), y});
    }
    return pts;
  };
  f << polyline(bars(hb), "#888") << polyline(bars(hs), "#c22") << "</svg>\n";

  std::ofstream out(path);
  if (!out || !(out << f.str())) throw std::runtime_error(path + ": cannot write the plot");
}

}  // namespace microsim
