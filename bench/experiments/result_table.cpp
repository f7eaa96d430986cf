#include "result_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace fluidcast::bench {

ResultTable::ResultTable(std::string experiment, std::vector<std::string> columns)
    : experiment_(std::move(experiment)), columns_(std::move(columns)) {}

void ResultTable::add_row(std::string setting, std::vector<double> figures, bool stable) {
  if (figures.size() != columns_.size())
    throw std::logic_error(fmt::format("{}: row '{}' has {} figures for {} columns", experiment_,
                                       setting, figures.size(), columns_.size()));
  rows_.push_back({std::move(setting), std::move(figures), stable});
}

std::string ResultTable::text() const {
  std::size_t setting_width = 7;
  for (const auto& r : rows_) setting_width = std::max(setting_width, r.setting.size());
  std::vector<std::size_t> widths;
  for (const auto& c : columns_) widths.push_back(std::max<std::size_t>(c.size(), 11));
  std::string out = fmt::format("# {}\n{:<{}}  {:<8}", experiment_, "setting", setting_width, "stable");
  for (std::size_t c = 0; c < columns_.size(); ++c) out += fmt::format("  {:>{}}", columns_[c], widths[c]);
  out += '\n';
  for (const auto& r : rows_) {
    out += fmt::format("{:<{}}  {:<8}", r.setting, setting_width, r.stable ? "yes" : "NO");
    for (std::size_t c = 0; c < columns_.size(); ++c) {
      const double v = r.figures[c];
      out += std::isfinite(v) ? fmt::format("  {:>{}.4g}", v, widths[c]) : fmt::format("  {:>{}}", "-", widths[c]);
    }
    out += '\n';
  }
  for (const auto& n : notes_) out += "  note: " + n + '\n';
  return out;
}

std::string ResultTable::json() const {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : rows_) {
    nlohmann::json figures = nlohmann::json::object();
    for (std::size_t c = 0; c < columns_.size(); ++c)
      figures[columns_[c]] = std::isfinite(r.figures[c]) ? nlohmann::json(r.figures[c]) : nlohmann::json(nullptr);
    rows.push_back({{"setting", r.setting}, {"stable", r.stable}, {"figures", figures}});
  }
  const nlohmann::json doc = {
      {"experiment", experiment_}, {"columns", columns_}, {"rows", rows}, {"notes", notes_}};
  return doc.dump(1);
}

}  // namespace fluidcast::bench
