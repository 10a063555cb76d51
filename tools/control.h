// One Control command, acknowledged end to end: what `uavloc ctl` does and
// what `uavloc serve --control` does for a button. It writes Control (seq =
// microseconds since the epoch: unique and larger than the runtime's own STOP
// seq 1) and returns once every member that must carry it out has echoed the
// seq in its Member heartbeat (control_seq):
//   pause, resume  every live world (held between ticks / stepping again)
//   checkpoint     the trainer (checkpoint.pb written atomically)
//   eval           the trainer (current weights on the suite, a row in eval.csv)
//   stop           the trainer (final checkpoint + policy), then everyone left
// The writer is TRANSIENT_LOCAL: a member that matches late still gets the
// order while we wait.
#pragma once

#include <string>

#include "common/proto/config.pb.h"
#include "common/proto/operating.pb.h"
#include "tools/operating.h"

namespace uavloc::cli {

// The command names ctl and serve accept: pause, resume, checkpoint, eval, stop.
bool IsControlCommand(const std::string& command);
// Default timeout: 30 s, eval 300 s (it evaluates a whole suite).
int DefaultControlTimeoutS(const std::string& command);

// Sends `command` (IsControlCommand) with `suite` (eval only) through
// `writer` (Topic::kControl on `bus`) and waits up to `timeout_s` for the
// acknowledgements, hearing members through `table`. The report says ok, or
// why not (timeout, refusal, nobody heard). The caller keeps writer and table
// for as long as it sends: a long-lived process (serve) makes them once.
proto::ControlReport SendControl(const proto::Config& config, bus::Bus& bus, MemberTable& table,
                                 bus::TopicWriter<bus::ControlMsg>& writer,
                                 const std::string& command, const std::string& suite,
                                 int timeout_s);

}  // namespace uavloc::cli
