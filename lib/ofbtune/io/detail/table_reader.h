#pragma once
// Reading TOML tables with type checks and unknown-key rejection: shared by the scenario reader
// and the campaign reader (internal: includes toml++, so only .cc files of io/ include it).
#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <toml++/toml.h>

#include "ofbtune/error.h"
#include "ofbtune/model/uncertainty.h"

namespace ofbtune {
namespace detail {

// Reads the keys of one TOML table, checking types, and reports any key it was not asked for.
class TableReader {
 public:
  TableReader(const toml::table* table, std::string source, std::string name)
      : table_(table), source_(std::move(source)), name_(std::move(name)) {}

  bool present() const { return table_ != nullptr; }
  bool has(const std::string& key) const { return table_ && table_->contains(key); }
  bool IsArray(const std::string& key) const { return has(key) && table_->get(key)->is_array(); }

  std::optional<double> Number(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (auto v = node->value<double>(); v && (node->is_floating_point() || node->is_integer())) return *v;
    throw Error(key, *node, "must be a number");
  }
  std::optional<std::int64_t> Integer(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (node->is_integer()) return node->value<std::int64_t>();
    throw Error(key, *node, "must be an integer");
  }
  std::optional<std::string> String(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (node->is_string()) return node->value<std::string>();
    throw Error(key, *node, "must be a string");
  }
  std::optional<bool> Boolean(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (node->is_boolean()) return node->value<bool>();
    throw Error(key, *node, "must be true or false");
  }
  std::optional<std::vector<std::string>> Strings(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    const toml::array* a = node->as_array();
    if (!a) throw Error(key, *node, "must be an array of strings");
    std::vector<std::string> out;
    for (const auto& e : *a) {
      if (!e.is_string()) throw Error(key, e, "must hold only strings");
      out.push_back(*e.value<std::string>());
    }
    return out;
  }
  /// The raw node (for a caller that checks its type itself); marks the key as read.
  const toml::node* Node(const std::string& key) { return Find(key); }
  /// The line of `key` in its file (0 if absent).
  int line(const std::string& key) const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    return node ? static_cast<int>(node->source().begin.line) : 0;
  }
  const std::string& source() const { return source_; }
  std::optional<std::vector<double>> Numbers(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    const toml::array* a = node->as_array();
    if (!a) throw Error(key, *node, "must be an array of numbers");
    std::vector<double> out;
    for (const auto& e : *a) {
      if (!(e.is_floating_point() || e.is_integer())) throw Error(key, e, "must hold only numbers");
      out.push_back(*e.value<double>());
    }
    return out;
  }
  /// A number or an array of numbers (Gamma: scalar or diagonal).
  std::optional<std::vector<double>> NumberOrNumbers(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    if (node->is_array()) return Numbers(key);
    return std::vector<double>{*Number(key)};
  }
  std::optional<Eigen::MatrixXd> Matrix(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    const toml::array* rows = node->as_array();
    if (!rows || rows->empty()) throw Error(key, *node, "must be an array of rows (arrays of numbers)");
    std::vector<std::vector<double>> values;
    for (const auto& r : *rows) {
      const toml::array* row = r.as_array();
      if (!row) throw Error(key, r, "must be an array of rows (arrays of numbers)");
      values.emplace_back();
      for (const auto& e : *row) {
        if (!(e.is_floating_point() || e.is_integer())) throw Error(key, e, "must hold only numbers");
        values.back().push_back(*e.value<double>());
      }
      if (values.back().size() != values.front().size()) throw Error(key, r, "rows must all have the same length");
    }
    Eigen::MatrixXd m(values.size(), values.front().size());
    for (size_t i = 0; i < values.size(); ++i)
      for (size_t j = 0; j < values[i].size(); ++j) m(i, j) = values[i][j];
    return m;
  }
  /// The array of rows at `key`, each of exactly `width` finite numbers (one per joint); any
  /// number of rows is read, none included (the caller checks the count); nullopt if the key is
  /// absent. An error names the row (1-based) and its line.
  std::optional<std::vector<std::vector<double>>> Rows(const std::string& key, size_t width) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    const toml::array* rows = node->as_array();
    if (!rows) throw Error(key, *node, "must be an array of rows (arrays of numbers)");
    std::vector<std::vector<double>> out;
    for (const auto& r : *rows) {
      const toml::array* row = r.as_array();
      const std::string which = "row " + std::to_string(out.size() + 1);
      if (!row) throw Error(key, r, which + " must be an array of numbers");
      out.emplace_back();
      for (const auto& e : *row) {
        if (!(e.is_floating_point() || e.is_integer())) throw Error(key, e, which + " must hold only numbers");
        const double x = *e.value<double>();
        if (!std::isfinite(x)) throw Error(key, e, which + " must hold finite numbers (got " + FormatNumber(x) + ")");
        out.back().push_back(x);
      }
      if (out.back().size() != width)
        throw Error(key, r, which + " has " + std::to_string(out.back().size()) + " entries; it must have " +
                                std::to_string(width) + " (one per joint)");
    }
    return out;
  }
  /// Numbers(key), each finite (the entry's line in the message).
  std::optional<std::vector<double>> FiniteNumbers(const std::string& key) {
    auto v = Numbers(key);
    if (!v) return v;
    const toml::array& a = *table_->get(key)->as_array();
    for (size_t i = 0; i < v->size(); ++i)
      if (!std::isfinite((*v)[i]))
        throw Error(key, a[i], "entry " + std::to_string(i + 1) + " must be finite (got " + FormatNumber((*v)[i]) + ")");
    return v;
  }
  /// A range: [lo, hi], or one number x for the fixed value [x, x].
  std::optional<UncertainRange> Range(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    return RangeOf(key, *node);
  }
  /// One range ([lo, hi] or a number) or a list of them ([[lo, hi], ...]).
  std::optional<std::vector<UncertainRange>> RangeList(const std::string& key) {
    const toml::node* node = Find(key);
    if (!node) return std::nullopt;
    const toml::array* a = node->as_array();
    if (!a || a->empty() || !(*a)[0].is_array()) return std::vector<UncertainRange>{RangeOf(key, *node)};
    std::vector<UncertainRange> out;
    for (const auto& e : *a) out.push_back(RangeOf(key, e));
    return out;
  }
  /// Throws for the first key of the table that was never asked for.
  void RejectUnknown(const std::vector<std::string>& allowed) const {
    if (!table_) return;
    for (const auto& [key, node] : *table_) {
      if (used_.count(std::string(key.str()))) continue;
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(source_ + ":" + std::to_string(node.source().begin.line) + ": unknown key '" + std::string(key.str()) +
                       "' in [" + name_ + "] (allowed: " + list + ")");
    }
  }
  std::string where(const std::string& key) const {
    const toml::node* node = table_ ? table_->get(key) : nullptr;
    return source_ + (node ? ":" + std::to_string(node->source().begin.line) : "") + ": " + name_ + "." + key;
  }

 private:
  UncertainRange RangeOf(const std::string& key, const toml::node& node) const {
    const std::string rule = "must be a range [lo, hi] of finite numbers with lo <= hi (or one number)";
    auto number = [&](const toml::node& e) {
      if (!(e.is_floating_point() || e.is_integer())) throw Error(key, e, rule);
      const double x = *e.value<double>();
      if (!std::isfinite(x)) throw Error(key, e, rule);
      return x;
    };
    if (!node.is_array()) {
      const double x = number(node);
      return {x, x};
    }
    const toml::array& a = *node.as_array();
    if (a.size() != 2) throw Error(key, node, rule);
    UncertainRange r{number(a[0]), number(a[1])};
    if (!(r.lo <= r.hi)) throw Error(key, node, rule + " (got [" + FormatNumber(r.lo) + ", " + FormatNumber(r.hi) + "])");
    return r;
  }
  const toml::node* Find(const std::string& key) {
    used_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }
  InputError Error(const std::string& key, const toml::node& node, const std::string& rule) const {
    return InputError(source_ + ":" + std::to_string(node.source().begin.line) + ": " + name_ + "." + key + " " + rule);
  }
  const toml::table* table_;
  std::string source_, name_;
  std::set<std::string> used_;
};

/// Parses TOML text; a syntax error is an InputError naming source, line and column.
inline toml::table ParseToml(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(source + ":" + std::to_string(e.source().begin.line) + ":" + std::to_string(e.source().begin.column) +
                     ": TOML syntax error: " + std::string(e.description()));
  }
}

/// The sub-table `key` of `root`, nullptr if absent; InputError naming the line if it is not a table.
inline const toml::table* SubTable(const toml::table& root, const std::string& key, const std::string& source) {
  const toml::node* node = root.get(key);
  if (!node) return nullptr;
  if (!node->is_table())
    throw InputError(source + ":" + std::to_string(node->source().begin.line) + ": '" + key + "' must be a table");
  return node->as_table();
}

}  // namespace detail
}  // namespace ofbtune
