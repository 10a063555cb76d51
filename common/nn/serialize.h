// Network parameters and Adam state <-> the checkpoint protobufs
// (common/proto/checkpoint.proto): one TensorPb per ParamSpec, in
// Parameters() order, values in the flat (torch row-major) layout.
#pragma once

#include "common/nn/adam.h"
#include "common/nn/network.h"
#include "common/proto/checkpoint.pb.h"

namespace uavloc::nn {

// Replaces policy->param with the network's tensors (config, version untouched).
void ParamsToProto(const Network& net, proto::PolicyPb* policy);
// Loads the tensors into `net`. Throws std::invalid_argument naming the tensor
// when a name, shape or value count differs from the network's layout (which
// is left unchanged then).
void ParamsFromProto(const proto::PolicyPb& policy, Network* net);

void AdamToProto(const Adam& adam, proto::AdamStatePb* out);
// Throws std::invalid_argument when the sizes do not match the optimiser.
void AdamFromProto(const proto::AdamStatePb& in, Adam* adam);

}  // namespace uavloc::nn
