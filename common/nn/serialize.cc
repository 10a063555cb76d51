#include "common/nn/serialize.h"

#include <stdexcept>
#include <string>

namespace uavloc::nn {
namespace {

std::string ShapeText(const std::vector<int>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

}  // namespace

void ParamsToProto(const Network& net, proto::PolicyPb* policy) {
  policy->clear_param();
  for (const ParamSpec& spec : net.Parameters()) {
    proto::TensorPb* t = policy->add_param();
    t->set_name(spec.name);
    for (int d : spec.shape) t->add_shape(d);
    t->mutable_value()->Add(net.params() + spec.offset, net.params() + spec.offset + spec.size());
  }
}

void ParamsFromProto(const proto::PolicyPb& policy, Network* net) {
  const std::vector<ParamSpec>& specs = net->Parameters();
  if (policy.param_size() != static_cast<int>(specs.size())) {
    throw std::invalid_argument("PolicyPb.param: " + std::to_string(policy.param_size()) +
                                " tensors, the network has " + std::to_string(specs.size()));
  }
  // Check everything before writing anything.
  for (size_t i = 0; i < specs.size(); ++i) {
    const proto::TensorPb& t = policy.param(static_cast<int>(i));
    const std::vector<int> shape(t.shape().begin(), t.shape().end());
    if (t.name() != specs[i].name || shape != specs[i].shape || t.value_size() != specs[i].size()) {
      throw std::invalid_argument("PolicyPb.param[" + std::to_string(i) + "] '" + t.name() + "' " +
                                  ShapeText(shape) + " with " + std::to_string(t.value_size()) +
                                  " values: expected '" + specs[i].name + "' " +
                                  ShapeText(specs[i].shape));
    }
  }
  for (size_t i = 0; i < specs.size(); ++i) {
    const proto::TensorPb& t = policy.param(static_cast<int>(i));
    std::copy(t.value().begin(), t.value().end(), net->params() + specs[i].offset);
  }
}

void AdamToProto(const Adam& adam, proto::AdamStatePb* out) {
  out->set_step(adam.step());
  out->mutable_m()->Assign(adam.m().begin(), adam.m().end());
  out->mutable_v()->Assign(adam.v().begin(), adam.v().end());
}

void AdamFromProto(const proto::AdamStatePb& in, Adam* adam) {
  adam->SetState(in.step(), std::vector<float>(in.m().begin(), in.m().end()),
                 std::vector<float>(in.v().begin(), in.v().end()));
}

}  // namespace uavloc::nn
