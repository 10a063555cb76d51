// The HTTP side of `uavloc serve` (docs/serve-api.md), on cpp-httplib (Debian's
// libcpp-httplib-dev: one header plus a small library, a thread-pool server
// with read / write timeouts and a body limit built in, and chunked responses,
// which is all Server-Sent Events need; WebSocket would add a second protocol
// for a one-way stream). The serve loop Publish()es snapshots; the page, the
// snapshot and the event stream are served from them, and POST /api/control
// calls back into the run behind a token. Nothing a client sends can block the
// serve loop: handlers only read the last published snapshot, streams are
// capped, and every connection has timeouts.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/proto/operating.pb.h"

namespace httplib {
class Server;
}

namespace uavloc::cli {

struct WebOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;
  bool control = false;
  std::string token;  // required on POST /api/control when control is on
};

class WebServer {
 public:
  using ControlFn = std::function<proto::ControlReport(const std::string& command)>;
  static constexpr int kMaxStreams = 8;
  static constexpr size_t kMaxBody = 1024;
  static constexpr size_t kMaxHeaderBytes = 8192;  // request line + headers

  WebServer(WebOptions options, ControlFn control);
  ~WebServer();  // stops and joins

  // Binds and serves on a thread of its own. Throws std::runtime_error naming
  // the address when it cannot bind.
  void Start();
  void Stop();
  // Thread-safe: the newest snapshot JSON, woken streams send it.
  void Publish(std::string snapshot);

 private:
  void Routes();
  std::shared_ptr<const std::string> Latest(uint64_t* version) const;

  WebOptions options_;
  ControlFn control_;
  std::unique_ptr<httplib::Server> http_;
  std::thread thread_;
  mutable std::mutex mu_;
  std::condition_variable changed_;
  std::shared_ptr<const std::string> snapshot_;
  uint64_t version_ = 0;
  std::atomic<bool> stopping_{false};
  std::atomic<int> streams_{0};
  std::mutex control_mu_;  // one command at a time
};

}  // namespace uavloc::cli
