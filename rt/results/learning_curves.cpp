#include "rt/results/learning_curves.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace microsim {
namespace {

double tumourPercent(const SessionRow& r) { return 100.0 * r.tumour_removed_fraction; }
double healthy(const SessionRow& r) { return r.healthy_removed_mm3; }
double score(const SessionRow& r) { return r.score; }
double safety(const SessionRow& r) { return r.safety; }
double efficiency(const SessionRow& r) { return r.efficiency; }
double overLimit(const SessionRow& r) { return r.over_limit_s; }
double contacts(const SessionRow& r) { return double(r.critical_contacts); }
double path(const SessionRow& r) { return r.path_length_mm; }

// Linear-interpolated quantile q (0..1) of sorted values.
double quantile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const double at = q * double(sorted.size() - 1);
  const size_t i = size_t(at);
  const double f = at - double(i);
  return i + 1 < sorted.size() ? sorted[i] * (1.0 - f) + sorted[i + 1] * f : sorted[i];
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '\'') out += "&apos;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

std::string number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

}  // namespace

const std::vector<Metric>& sessionMetrics() {
  static const std::vector<Metric> m = {{"tumour_removed_percent", "tumour removed [%]", true, &tumourPercent},
                                        {"healthy_removed_mm3", "healthy tissue removed [mm3]", false, &healthy},
                                        {"safety", "safety (0-100)", true, &safety},
                                        {"efficiency", "efficiency (0-100)", true, &efficiency},
                                        {"over_limit_s", "time over the force limits [s]", false, &overLimit},
                                        {"critical_contacts", "contacts with critical structures", false, &contacts},
                                        {"path_length_mm", "tool-tip path [mm]", false, &path},
                                        {"score", "score", true, &score}};
  return m;
}

std::vector<SessionRow> referenceFor(const std::vector<SessionRow>& all, const std::vector<std::string>& experts,
                                     const std::string& trainee) {
  std::vector<SessionRow> ref;
  for (const SessionRow& r : all)
    if (r.trainee != trainee && std::find(experts.begin(), experts.end(), r.trainee) != experts.end()) ref.push_back(r);
  return ref;
}

double percentileAgainst(const Metric& m, double value, const std::vector<SessionRow>& reference) {
  if (reference.empty()) return -1.0;
  size_t beaten = 0;
  for (const SessionRow& r : reference) {
    const double v = m.value(r);
    if (m.higher_is_better ? value >= v : value <= v) ++beaten;
  }
  return 100.0 * double(beaten) / double(reference.size());
}

void writeLearningCurvesSvg(const std::string& path, const std::string& trainee, const std::vector<SessionRow>& sessions,
                            const std::vector<SessionRow>& reference) {
  const std::vector<Metric>& metrics = sessionMetrics();
  constexpr int kW = 830, kPanelH = 210, kTop = 50, kLeft = 90, kPlotW = 620, kPlotH = 150;
  const int height = kTop + int(metrics.size()) * kPanelH + 10;
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << height
    << "' font-family='sans-serif' font-size='12'>\n<rect width='100%' height='100%' fill='white'/>\n"
    << "<text x='" << kLeft << "' y='24' font-size='15'>microsim: learning curves of " << escape(trainee) << " ("
    << sessions.size() << " sessions; reference: " << reference.size() << " expert sessions)</text>\n";
  const size_t n = std::max<size_t>(sessions.size(), 2);
  for (size_t p = 0; p < metrics.size(); ++p) {
    const Metric& m = metrics[p];
    const int y0 = kTop + int(p) * kPanelH;
    std::vector<double> ref;
    for (const SessionRow& r : reference) ref.push_back(m.value(r));
    std::sort(ref.begin(), ref.end());
    double lo = 0.0, hi = 1.0;
    for (const SessionRow& s : sessions) hi = std::max(hi, m.value(s));
    for (double v : ref) hi = std::max(hi, v);
    hi *= 1.1;
    auto px = [&](size_t i) { return kLeft + double(i) * kPlotW / double(n - 1); };
    auto py = [&](double v) { return y0 + 20 + kPlotH - (v - lo) / (hi - lo) * kPlotH; };
    f << "<text x='" << kLeft << "' y='" << y0 + 12 << "' font-weight='bold'>" << m.label
      << (m.higher_is_better ? " (higher is better)" : " (lower is better)") << "</text>\n";
    f << "<rect x='" << kLeft << "' y='" << y0 + 20 << "' width='" << kPlotW << "' height='" << kPlotH
      << "' fill='none' stroke='black'/>\n";
    for (int t = 0; t <= 4; ++t) {  // y axis: five ticks
      const double v = lo + (hi - lo) * t / 4.0;
      f << "<line x1='" << kLeft - 5 << "' y1='" << py(v) << "' x2='" << kLeft << "' y2='" << py(v) << "' stroke='black'/>"
        << "<text x='" << kLeft - 8 << "' y='" << py(v) + 4 << "' text-anchor='end'>" << number(v) << "</text>\n";
    }
    for (size_t i = 0; i < sessions.size(); ++i)  // x axis: the session number
      f << "<text x='" << px(i) << "' y='" << y0 + 20 + kPlotH + 16 << "' text-anchor='middle'>" << i + 1 << "</text>\n";
    if (!ref.empty()) {
      const double q10 = quantile(ref, 0.1), q50 = quantile(ref, 0.5), q90 = quantile(ref, 0.9);
      f << "<rect x='" << kLeft << "' y='" << py(q90) << "' width='" << kPlotW << "' height='" << py(q10) - py(q90)
        << "' fill='#cde' opacity='0.6'/>\n"
        << "<line x1='" << kLeft << "' y1='" << py(q50) << "' x2='" << kLeft + kPlotW << "' y2='" << py(q50)
        << "' stroke='#369' stroke-dasharray='6,4'/>\n"
        << "<text x='" << kLeft + kPlotW + 4 << "' y='" << py(q50) + 4 << "' fill='#369'>experts' median</text>\n";
    }
    std::string line;
    for (size_t i = 0; i < sessions.size(); ++i) {
      line += (i ? " " : "") + number(px(i)) + "," + number(py(m.value(sessions[i])));
      f << "<circle cx='" << px(i) << "' cy='" << py(m.value(sessions[i])) << "' r='3.5' fill='#c22'/>\n";
    }
    if (sessions.size() > 1) f << "<polyline points='" << line << "' fill='none' stroke='#c22'/>\n";
  }
  f << "<text x='" << kLeft << "' y='" << height - 2 << "' fill='#666'>x: session number; band: the experts' 10th-90th "
                                                     "percentile</text>\n</svg>\n";
  if (!f) throw std::runtime_error(path + ": writing failed");
}

}  // namespace microsim
