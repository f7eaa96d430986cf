#pragma once
/// One experiment's results: a row per setting with named figures and a stability flag, printed
/// as an aligned table or as JSON for scripts/report.

#include <string>
#include <utility>
#include <vector>

namespace fluidcast::bench {

/// Rows of (setting, figures, stable) in the order they were measured.
class ResultTable {
 public:
  /// `experiment` names the subcommand; `columns` are the figure names every row carries.
  ResultTable(std::string experiment, std::vector<std::string> columns);

  /// One setting's measurement; `figures` in the order of the columns. NaN prints as "-".
  void add_row(std::string setting, std::vector<double> figures, bool stable = true);
  /// A sentence about how the figures were made (printed under the table, kept in the JSON).
  void add_note(std::string note) { notes_.push_back(std::move(note)); }

  /// The aligned text table.
  [[nodiscard]] std::string text() const;
  /// {"experiment", "columns", "rows": [{"setting", "stable", "figures": {...}}], "notes"}.
  [[nodiscard]] std::string json() const;

 private:
  struct Row {
    std::string setting;
    std::vector<double> figures;
    bool stable = true;
  };
  std::string experiment_;
  std::vector<std::string> columns_;
  std::vector<Row> rows_;
  std::vector<std::string> notes_;
};

}  // namespace fluidcast::bench
