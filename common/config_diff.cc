#include "common/config_diff.h"

#include <google/protobuf/text_format.h>

#include <stdexcept>

namespace uavloc {
namespace pb = google::protobuf;

namespace {

std::string ValueText(const pb::Message& m, const pb::FieldDescriptor* f, int index) {
  std::string v;
  pb::TextFormat::PrintFieldValueToString(m, f, index, &v);
  return v;
}

std::string RepeatedText(const pb::Message& m, const pb::FieldDescriptor* f) {
  const int n = m.GetReflection()->FieldSize(m, f);
  std::string out = "[";
  for (int i = 0; i < n; ++i) out += (i ? ", " : "") + ValueText(m, f, i);
  return out + "]";
}

void Compare(const pb::Message& a, const pb::Message& b, const std::string& prefix,
             const std::set<std::string>& skip, std::vector<FieldDifference>* out) {
  const pb::Descriptor* d = a.GetDescriptor();
  const pb::Reflection* ra = a.GetReflection();
  const pb::Reflection* rb = b.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const pb::FieldDescriptor* f = d->field(i);
    const std::string path = prefix.empty() ? f->name() : prefix + "." + f->name();
    if (skip.count(path)) continue;
    if (f->is_repeated()) {
      const std::string va = RepeatedText(a, f), vb = RepeatedText(b, f);
      if (va != vb) out->push_back({path, va, vb});
    } else if (f->type() == pb::FieldDescriptor::TYPE_MESSAGE) {
      // GetMessage returns the default instance when unset: unset = defaults.
      Compare(ra->GetMessage(a, f), rb->GetMessage(b, f), path, skip, out);
    } else {
      const std::string va = ValueText(a, f, -1), vb = ValueText(b, f, -1);
      if (va != vb) out->push_back({path, va, vb});
    }
  }
}

}  // namespace

std::vector<FieldDifference> DifferingFields(const pb::Message& a, const pb::Message& b,
                                             const std::string& prefix,
                                             const std::set<std::string>& skip) {
  if (a.GetDescriptor() != b.GetDescriptor())
    throw std::invalid_argument("DifferingFields: " + a.GetTypeName() + " against " +
                                b.GetTypeName());
  std::vector<FieldDifference> out;
  Compare(a, b, prefix, skip, &out);
  return out;
}

std::string DescribeDifferences(const std::vector<FieldDifference>& diffs,
                                const std::string& first_name, const std::string& second_name) {
  std::string out;
  for (const FieldDifference& d : diffs) {
    out += (out.empty() ? "" : "; ") + d.path + ": " + d.first + " (" + first_name + ") vs " +
           d.second + " (" + second_name + ")";
  }
  return out;
}

}  // namespace uavloc
