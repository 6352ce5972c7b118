#pragma once
// Named numeric parameters of a control law, as read from a scenario or graph file. A law reads
// what it needs at construction and rejects the rest, so a typo never goes unnoticed.
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "pkm/types.h"

namespace pkm::controllers {

class ParameterError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// name → values. A scalar is a one-element vector; per-joint gains have n elements (or one,
/// broadcast to every joint).
class ParameterSet {
 public:
  ParameterSet() = default;
  ParameterSet(std::initializer_list<std::pair<const std::string, std::vector<double>>> values)
      : values_(values) {}

  void set(const std::string& name, std::vector<double> values) {
    values_[name] = std::move(values);
  }
  bool has(const std::string& name) const { return values_.count(name) != 0; }
  const std::map<std::string, std::vector<double>>& values() const { return values_; }

 private:
  std::map<std::string, std::vector<double>> values_;
};

/// Reads a ParameterSet for one law, with errors that name the law, the parameter, what was
/// expected and what was given; finish() rejects any parameter the law did not read.
class ParameterReader {
 public:
  ParameterReader(std::string law, const ParameterSet& set) : law_(std::move(law)), set_(set) {}

  double scalar(const std::string& name) const;
  double scalar(const std::string& name, double fallback) const;
  /// n values, or one broadcast to n.
  JointVector per_joint(const std::string& name, int n) const;
  JointVector per_joint(const std::string& name, int n, double fallback) const;
  /// Exactly `size` values (or one broadcast), e.g. per-parameter adaptation gains.
  Eigen::VectorXd vector(const std::string& name, int size) const;
  Eigen::VectorXd vector(const std::string& name, int size, const Eigen::VectorXd& fallback) const;
  /// Throws ParameterError listing unread parameters (and the ones this law accepts).
  void finish() const;
  const std::string& law() const { return law_; }

 private:
  const std::vector<double>& lookup(const std::string& name) const;
  std::string law_;
  const ParameterSet& set_;
  mutable std::set<std::string> read_;   // given and read
  mutable std::set<std::string> known_;  // every name this law asked for, given or not
};

}  // namespace pkm::controllers
