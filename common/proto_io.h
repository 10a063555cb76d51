// Durable protobuf files: checkpoints and policies are written atomically
// (temp file in the same directory, fsync, rename, fsync of the directory) so a
// crash mid-write never leaves a truncated checkpoint behind.
#pragma once

#include <google/protobuf/message.h>

#include <string>

namespace uavloc {

// Throws std::runtime_error naming the path and the failing system call.
void WriteProtoAtomic(const std::string& path, const google::protobuf::Message& message);
// Throws std::invalid_argument naming the path if missing or not a valid message.
void ReadProto(const std::string& path, google::protobuf::Message* message);

}  // namespace uavloc
