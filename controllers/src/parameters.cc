#include "pkm/controllers/parameters.h"

#include <cmath>

namespace pkm::controllers {

const std::vector<double>& ParameterReader::lookup(const std::string& name) const {
  known_.insert(name);
  const auto it = set_.values().find(name);
  if (it == set_.values().end())
    throw ParameterError("law " + law_ + ": missing parameter '" + name + "'");
  read_.insert(name);
  for (double v : it->second)
    if (!std::isfinite(v))
      throw ParameterError("law " + law_ + ": parameter '" + name + "' has a non-finite value");
  return it->second;
}

double ParameterReader::scalar(const std::string& name) const {
  const auto& v = lookup(name);
  if (v.size() != 1)
    throw ParameterError("law " + law_ + ": parameter '" + name + "' expects 1 value, got " +
                         std::to_string(v.size()));
  return v[0];
}

double ParameterReader::scalar(const std::string& name, double fallback) const {
  known_.insert(name);
  return set_.has(name) ? scalar(name) : fallback;
}

JointVector ParameterReader::per_joint(const std::string& name, int n) const {
  const auto& v = lookup(name);
  if (v.size() == 1) return JointVector::Constant(n, v[0]);
  if (static_cast<int>(v.size()) != n)
    throw ParameterError("law " + law_ + ": parameter '" + name + "' expects 1 or " +
                         std::to_string(n) + " values (one per actuator), got " +
                         std::to_string(v.size()));
  JointVector out(n);
  for (int i = 0; i < n; ++i) out[i] = v[i];
  return out;
}

JointVector ParameterReader::per_joint(const std::string& name, int n, double fallback) const {
  known_.insert(name);
  return set_.has(name) ? per_joint(name, n) : JointVector::Constant(n, fallback);
}

Eigen::VectorXd ParameterReader::vector(const std::string& name, int size) const {
  const auto& v = lookup(name);
  if (v.size() == 1) return Eigen::VectorXd::Constant(size, v[0]);
  if (static_cast<int>(v.size()) != size)
    throw ParameterError("law " + law_ + ": parameter '" + name + "' expects 1 or " +
                         std::to_string(size) + " values, got " + std::to_string(v.size()));
  return Eigen::Map<const Eigen::VectorXd>(v.data(), size);
}

Eigen::VectorXd ParameterReader::vector(const std::string& name, int size,
                                        const Eigen::VectorXd& fallback) const {
  known_.insert(name);
  return set_.has(name) ? vector(name, size) : fallback;
}

void ParameterReader::finish() const {
  std::string unknown;
  for (const auto& [name, values] : set_.values())
    if (!read_.count(name)) unknown += (unknown.empty() ? "'" : ", '") + name + "'";
  if (unknown.empty()) return;
  std::string accepted;
  for (const auto& n : known_) accepted += (accepted.empty() ? "" : ", ") + n;
  throw ParameterError("law " + law_ + ": unknown parameter " + unknown +
                       (accepted.empty() ? "" : "; this law takes: " + accepted));
}

}  // namespace pkm::controllers
