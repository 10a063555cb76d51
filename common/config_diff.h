// Field-by-field comparison of two config messages by value: a field left
// unset and one set to its default are the same setting (proto2 presence is
// not a difference a user can see). Used to tell a model's training config
// from the config it is evaluated with (agent/learned/trained_config.h).
#pragma once

#include <google/protobuf/message.h>

#include <set>
#include <string>
#include <vector>

namespace uavloc {

struct FieldDifference {
  std::string path;           // e.g. "env.radio.enabled"
  std::string first, second;  // the two values in text format
};

// Every scalar field (recursing into sub-messages) whose value differs between
// `a` and `b`, which must be of the same type. `prefix` starts each path (e.g.
// "env"); paths in `skip` (and everything below them) are not compared.
std::vector<FieldDifference> DifferingFields(const google::protobuf::Message& a,
                                             const google::protobuf::Message& b,
                                             const std::string& prefix,
                                             const std::set<std::string>& skip = {});

// "env.a: X (first) vs Y (second); env.b: ..." with the two sides named.
std::string DescribeDifferences(const std::vector<FieldDifference>& diffs,
                                const std::string& first_name, const std::string& second_name);

}  // namespace uavloc
