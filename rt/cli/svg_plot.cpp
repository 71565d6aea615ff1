#include "rt/cli/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <vector>
#include <stdexcept>

namespace microsim {

void writePeriodErrorSvg(const std::string& path, const Histogram& sys, const Histogram& base, const std::string& title) {
  constexpr int kW = 900, kH = 420, kL = 70, kR = 20, kT = 40, kB = 50;
  const double max_us = std::max(50.0, std::ceil(std::max(sys.quantile(0.9999), base.quantile(0.9999)) / 50.0) * 50.0);
  const int bins = 100;
  const double bw = max_us / bins;
  auto binned = [&](const Histogram& h) {
    std::vector<double> v(bins + 1, 0.0);
    for (size_t b = 0; b < h.binCount(); ++b) v[std::min<size_t>(size_t(double(b) / bw), bins)] += double(h.bin(b));
    return v;
  };
  const std::vector<double> s = binned(sys), b = binned(base);
  const double top = std::log10(1.0 + std::max(*std::max_element(s.begin(), s.end()), *std::max_element(b.begin(), b.end())));
  auto poly = [&](const std::vector<double>& v) {
    std::string pts;
    for (int i = 0; i <= bins; ++i) {
      const double x = kL + (kW - kL - kR) * double(i) / bins;
      const double y = kH - kB - (kH - kT - kB) * std::log10(1.0 + v[size_t(i)]) / std::max(top, 1e-9);
      pts += std::to_string(x) + "," + std::to_string(y) + " ";
    }
    return pts;
  };
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write the plot");
  f << "<svg xmlns='http://www.w3.org/2000/svg' width='" << kW << "' height='" << kH << "' font-family='sans-serif' font-size='12'>\n"
    << "<rect width='100%' height='100%' fill='white'/>\n"
    << "<text x='" << kL << "' y='22' font-size='15'>" << title << "</text>\n"
    << "<line x1='" << kL << "' y1='" << kH - kB << "' x2='" << kW - kR << "' y2='" << kH - kB << "' stroke='black'/>\n"
    << "<line x1='" << kL << "' y1='" << kT << "' x2='" << kL << "' y2='" << kH - kB << "' stroke='black'/>\n";
  for (int i = 0; i <= 10; ++i) {
    const double x = kL + (kW - kL - kR) * i / 10.0;
    f << "<text x='" << x - 10 << "' y='" << kH - kB + 18 << "'>" << int(max_us * i / 10) << "</text>\n";
  }
  f << "<text x='" << (kW / 2 - 80) << "' y='" << kH - 10 << "'>period error [µs] (last bin: beyond)</text>\n"
    << "<text x='12' y='" << kT + 10 << "'>log10(1+ticks)</text>\n"
    << "<polyline fill='none' stroke='#888' stroke-width='2' points='" << poly(b) << "'/>\n"
    << "<polyline fill='none' stroke='#c22' stroke-width='2' points='" << poly(s) << "'/>\n"
    << "<text x='" << kW - 260 << "' y='" << kT + 10 << "' fill='#888'>baseline bare loop p99 " << base.quantile(0.99) << " µs</text>\n"
    << "<text x='" << kW - 260 << "' y='" << kT + 28 << "' fill='#c22'>system p99 " << sys.quantile(0.99) << " µs</text>\n"
    << "</svg>\n";
}

}  // namespace microsim
