// Test hook for the receivers' defences against garbled bytes: a Fast DDS
// participant that publishes arbitrary payloads on a topic under the topic's
// real type name, so every reader on the domain (either vendor) receives bytes
// that no generated serializer would produce. Keyless topics only (a keyless
// writer cannot match a keyed reader). Not for production use.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/bus/bus.h"

namespace uavloc::bus {

class RawWriterForTest {
 public:
  virtual ~RawWriterForTest() = default;
  // Publishes a little-endian plain-CDR encapsulation header followed by `body`.
  virtual bool Write(const std::vector<uint8_t>& body) = 0;
  virtual bool WaitForMatched(int n, Millis timeout) = 0;
};

// Throws std::invalid_argument for a keyed topic or without UAVLOC_WITH_DDS.
std::unique_ptr<RawWriterForTest> MakeRawWriterForTest(int domain_id, Topic topic);

}  // namespace uavloc::bus
