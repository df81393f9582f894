#include "report.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <numeric>

#include "sightline/core/units.hpp"

namespace sightline::cli {

using json = nlohmann::json;

namespace {
double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}
}  // namespace

std::string bench_markdown(const BenchTable& table, const std::vector<std::string>& methods,
                           const std::vector<std::string>& models, int runs) {
  std::string md = "| method | metric |";
  for (const auto& m : models) md += " " + m + " |";
  md += " mean |\n|---|---|";
  for (std::size_t i = 0; i <= models.size(); ++i) md += "---|";
  md += "\n";
  struct Metric {
    const char* name;
    std::vector<double> BenchCell::*field;
    const char* fmt;
  };
  const Metric metrics[] = {
      {"C2", &BenchCell::c2, "{:.3f}"},         {"C4", &BenchCell::c4, "{:.3f}"},
      {"C6", &BenchCell::c6, "{:.3f}"},         {"AUC", &BenchCell::auc, "{:.3f}"},
      {"T (s)", &BenchCell::seconds, "{:.3f}"}, {"views", &BenchCell::views, "{:.0f}"}};
  for (const auto& method : methods) {
    if (!table.count(method)) continue;
    for (const auto& metric : metrics) {
      md += "| " + method + " | " + metric.name + " |";
      double total = 0;
      int n = 0;
      for (const auto& model : models) {
        auto it = table.at(method).find(model);
        if (it == table.at(method).end()) {
          md += " - |";
          continue;
        }
        const double v = mean(it->second.*(metric.field));
        md += " " + fmt::format(fmt::runtime(metric.fmt), v) + " |";
        total += v;
        ++n;
      }
      md +=
          " " + (n ? fmt::format(fmt::runtime(metric.fmt), total / n) : std::string("-")) + " |\n";
    }
  }
  md += fmt::format(
      "\nMeans over {} run(s) (seeds 1..{}). T: seconds, everything but surface "
      "sampling. views: viewpoints simulated.\n",
      runs, runs);
  return md;
}

}  // namespace sightline::cli
