// Keeps the first text-format parse error as "source:line:col: message"
// (1-based), for config and suite files alike.
#pragma once

#include <google/protobuf/io/tokenizer.h>

#include <string>

namespace uavloc {

class FirstParseError : public google::protobuf::io::ErrorCollector {
 public:
  explicit FirstParseError(std::string source) : source_(std::move(source)) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!error_.empty()) return;
    error_ = source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " +
             message;
  }
  const std::string& error() const { return error_; }

 private:
  std::string source_;
  std::string error_;
};

}  // namespace uavloc
