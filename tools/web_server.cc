#include "tools/web_server.h"

#include <httplib.h>

#include <cctype>
#include <chrono>
#include <stdexcept>

#include "common/report/eval_format.h"
#include "tools/control.h"
#include "tools/web_page.h"  // generated from tools/web/index.html (kWebPage)

namespace uavloc::cli {
namespace {

void Json(httplib::Response& res, int status, const std::string& body) {
  res.status = status;
  res.set_header("Cache-Control", "no-store");
  res.set_content(body, "application/json");
}

void Refuse(httplib::Response& res, int status, const std::string& error) {
  Json(res, status, "{\"ok\":false,\"error\":" + JsonQuote(error) + "}");
}

// Compares in time independent of where the strings first differ.
bool SameToken(const std::string& a, const std::string& b) {
  if (a.size() != b.size() || a.empty()) return false;
  unsigned char diff = 0;
  for (size_t i = 0; i < a.size(); ++i) diff |= (unsigned char)(a[i] ^ b[i]);
  return diff == 0;
}

// {"command": "pause"} -> "pause"; "" when the body is not exactly that shape
// (one object with one string member "command", whitespace allowed). The body
// is at most kMaxBody bytes (httplib answers 413 beyond).
std::string CommandOf(const std::string& body) {
  size_t i = 0;
  auto space = [&] {
    while (i < body.size() && std::isspace(static_cast<unsigned char>(body[i]))) ++i;
  };
  auto expect = [&](const std::string& token) {
    space();
    if (body.compare(i, token.size(), token) != 0) return false;
    i += token.size();
    return true;
  };
  if (!expect("{") || !expect("\"command\"") || !expect(":") || !expect("\"")) return "";
  const size_t close = body.find('"', i);
  if (close == std::string::npos) return "";
  const std::string command = body.substr(i, close - i);
  i = close + 1;
  if (!expect("}")) return "";
  space();
  return i == body.size() ? command : "";
}

}  // namespace

WebServer::WebServer(WebOptions options, ControlFn control)
    : options_(std::move(options)),
      control_(std::move(control)),
      http_(std::make_unique<httplib::Server>()) {
  Routes();
}

WebServer::~WebServer() { Stop(); }

void WebServer::Start() {
  if (!http_->bind_to_port(options_.bind.c_str(), options_.port))
    throw std::runtime_error("cannot listen on " + options_.bind + ":" +
                             std::to_string(options_.port) +
                             " (in use, or not an address of this host?); pick --port / --bind");
  thread_ = std::thread([this] { http_->listen_after_bind(); });
}

void WebServer::Stop() {
  stopping_ = true;
  changed_.notify_all();
  http_->stop();
  if (thread_.joinable()) thread_.join();
}

void WebServer::Publish(std::string snapshot) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    snapshot_ = std::make_shared<const std::string>(std::move(snapshot));
    ++version_;
  }
  changed_.notify_all();
}

std::shared_ptr<const std::string> WebServer::Latest(uint64_t* version) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (version != nullptr) *version = version_;
  return snapshot_;
}

void WebServer::Routes() {
  httplib::Server& s = *http_;
  s.set_read_timeout(5, 0);   // a slow client is dropped, not waited for
  s.set_write_timeout(5, 0);  // a stream nobody reads ends
  s.set_keep_alive_max_count(100);
  s.set_keep_alive_timeout(5);
  s.set_payload_max_length(kMaxBody);
  // Each event stream holds a worker thread: leave as many again for the rest.
  s.new_task_queue = [] { return new httplib::ThreadPool(2 * kMaxStreams); };
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
    Refuse(res, 500, "internal error");
  });
  // cpp-httplib bounds each header line (8 KiB), not their sum: bound that here.
  s.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    size_t bytes = req.method.size() + req.target.size();
    for (const auto& [key, value] : req.headers) bytes += key.size() + value.size() + 4;
    if (bytes <= kMaxHeaderBytes) return httplib::Server::HandlerResponse::Unhandled;
    Refuse(res, 431, "request headers over " + std::to_string(kMaxHeaderBytes) + " bytes");
    return httplib::Server::HandlerResponse::Handled;
  });

  s.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_content(kWebPage, "text/html; charset=utf-8");
  });
  s.Get("/api/state", [this](const httplib::Request&, httplib::Response& res) {
    const auto snap = Latest(nullptr);
    Json(res, 200, snap ? *snap : std::string("{}"));
  });
  s.Get("/api/events", [this](const httplib::Request&, httplib::Response& res) {
    if (streams_.fetch_add(1) >= kMaxStreams) {
      streams_.fetch_sub(1);
      Refuse(res, 503, "too many event streams (at most " + std::to_string(kMaxStreams) + ")");
      return;
    }
    res.set_header("Cache-Control", "no-store");
    auto last = std::make_shared<uint64_t>(0);
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, last](size_t, httplib::DataSink& sink) {
          std::shared_ptr<const std::string> snap;
          {
            std::unique_lock<std::mutex> lock(mu_);
            changed_.wait_for(lock, std::chrono::seconds(1),
                              [&] { return stopping_ || version_ > *last; });
            if (stopping_) return false;
            if (version_ > *last) *last = version_, snap = snapshot_;
          }
          // A comment line each idle second finds a closed connection.
          const std::string event = snap ? "data: " + *snap + "\n\n" : ": idle\n\n";
          return sink.write(event.data(), event.size()) && sink.is_writable();
        },
        [this](bool) { streams_.fetch_sub(1); });
  });
  s.Post("/api/control", [this](const httplib::Request& req, httplib::Response& res) {
    if (req.body.size() > kMaxBody) return Refuse(res, 413, "body over 1 KiB");  // chunked ones
    if (!options_.control)
      return Refuse(res, 403, "control is off (start uavloc serve with --control)");
    if (!SameToken(req.get_header_value("X-Uavloc-Token"), options_.token))
      return Refuse(res, 403, "missing or wrong token (X-Uavloc-Token: the token serve printed)");
    const std::string command = CommandOf(req.body);
    if (!IsControlCommand(command))
      return Refuse(res, 400, "expected a body {\"command\": C} with C one of pause, resume, "
                              "checkpoint, eval, stop");
    std::unique_lock<std::mutex> one(control_mu_, std::try_to_lock);
    if (!one.owns_lock()) return Refuse(res, 409, "another command is in progress");
    const proto::ControlReport r = control_(command);
    if (!r.ok()) return Refuse(res, 502, command + ": " + r.error());
    Json(res, 200, "{\"ok\":true,\"command\":" + JsonQuote(command) + ",\"message\":" +
                       JsonQuote(command + ": done in " + std::to_string(r.elapsed_ms()) + " ms") +
                       "}");
  });
  // Known paths, other methods.
  auto not_allowed = [](const httplib::Request&, httplib::Response& res) {
    Refuse(res, 405, "method not allowed");
  };
  for (const char* path : {"/", "/api/state", "/api/events"}) {
    s.Post(path, not_allowed);
    s.Put(path, not_allowed);
    s.Delete(path, not_allowed);
  }
  s.Get("/api/control", not_allowed);
  s.Put("/api/control", not_allowed);
  s.Delete("/api/control", not_allowed);
}

}  // namespace uavloc::cli
