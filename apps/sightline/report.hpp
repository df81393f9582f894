// Markdown and PNG output of the benchmark (the plan document is written by the library).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace sightline::cli {

/// One benchmark cell: a model x method, averaged over runs.
struct BenchCell {
  std::vector<double> c2, c4, c6, auc, seconds, views;
  std::vector<std::vector<double>> curves;
};
using BenchTable = std::map<std::string, std::map<std::string, BenchCell>>;  // method -> model

/// Markdown laid out like the paper's Table II: rows C2, C4, C6, AUC, T per method, a column per
/// model, then the mean; values are means over runs.
std::string bench_markdown(const BenchTable& table, const std::vector<std::string>& methods,
                           const std::vector<std::string>& models, int runs);

/// PNG plot of the mean coverage curves per method (the paper's Fig. 10 b), written atomically.
void write_curves_png(const std::string& path, const BenchTable& table,
                      const std::vector<std::string>& methods);

}  // namespace sightline::cli
