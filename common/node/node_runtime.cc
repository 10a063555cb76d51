// Plumbing shared by the runtime processes (contract in node_runtime.h).
#include "common/node/node_runtime.h"

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

#include "common/bus/security.h"

namespace uavloc::node {

int64_t Incarnation() {
  static const int64_t value = std::chrono::duration_cast<std::chrono::microseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count();
  return value;
}

void StopSignal::Attach(bus::Bus* bus) {
  std::lock_guard<std::mutex> lock(mu_);
  bus_ = bus;
  if (stopped_.load() && bus_) bus_->Wake();
}

void StopSignal::Detach() {
  std::lock_guard<std::mutex> lock(mu_);
  bus_ = nullptr;
}

void StopSignal::Stop() {
  std::lock_guard<std::mutex> lock(mu_);
  stopped_.store(true);
  if (bus_) bus_->Wake();
}

TeardownDeadline::~TeardownDeadline() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    done_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

namespace {
volatile std::sig_atomic_t g_teardown_code = 0;
extern "C" void AbortInTeardown(int) {
  static const char kMsg[] =
      "uavloc: the DDS vendor aborted while tearing down after the node finished: exiting with "
      "the node's status\n";
  (void)!write(2, kMsg, sizeof kMsg - 1);  // async-signal-safe, unlike Log
  _exit(int(g_teardown_code));
}
}  // namespace

void TeardownDeadline::Arm(int exit_code) {
  if (thread_.joinable()) return;
  g_teardown_code = exit_code;
  std::signal(SIGABRT, AbortInTeardown);
  thread_ = std::thread([this, exit_code] {
    std::unique_lock<std::mutex> lock(mu_);
    if (cv_.wait_for(lock, limit_, [this] { return done_; })) return;
    Log("DDS teardown still running " + std::to_string(limit_.count()) +
        " ms after the node finished: exiting with status " + std::to_string(exit_code) +
        " without it");
    std::fflush(nullptr);
    _exit(exit_code);
  });
}

// ---------------------------------------------------------------- heartbeat
Heartbeat::Heartbeat(bus::Bus& bus, const bus::MemberMsg& self, std::chrono::milliseconds period)
    : writer_(bus.Writer<bus::MemberMsg>(bus::Topic::kMember)), period_(period), msg_(self) {
  msg_.incarnation = Incarnation();
  char host[256] = {};
  if (gethostname(host, sizeof host - 1) == 0) msg_.host = host;
  if (msg_.host.size() > bus::kMaxHostName) msg_.host.resize(bus::kMaxHostName);
  msg_.pid = int32_t(getpid());
  if (const auto& sec = bus::ProcessSecurity()) msg_.cert_expiry = sec->certificate_not_after;
  rate_time_ = std::chrono::steady_clock::now();
  thread_ = std::thread([this] {
    std::unique_lock<std::mutex> lock(mu_);
    while (!quit_) {
      Stamp(&msg_);
      bus::MemberMsg m = msg_;
      ++msg_.heartbeat;
      lock.unlock();
      writer_->Write(m);
      lock.lock();
      cv_.wait_for(lock, period_, [&] { return quit_; });
    }
  });
}

Heartbeat::~Heartbeat() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
  // Best effort, twice: a lost LEAVING only delays the others by one timeout.
  Publish(bus::MemberState::kLeaving);
  Publish(bus::MemberState::kLeaving);
}

void Heartbeat::Publish(bus::MemberState s) {
  bus::MemberMsg m;
  {
    std::lock_guard<std::mutex> lock(mu_);
    msg_.state = s;
    Stamp(&msg_);
    m = msg_;
    ++msg_.heartbeat;
  }
  writer_->Write(m);
}

void Heartbeat::Stamp(bus::MemberMsg* m) {
  const auto now = std::chrono::steady_clock::now();
  const int64_t p = progress_.load(std::memory_order_relaxed);
  const double dt = std::chrono::duration<double>(now - rate_time_).count();
  // A rate over at least half a period: a transition published at once must
  // not turn two ticks in a millisecond into thousands per second.
  if (dt >= 0.5 * std::chrono::duration<double>(period_).count()) {
    m->rate = float(std::max<int64_t>(0, p - rate_progress_) / dt);
    rate_progress_ = p;
    rate_time_ = now;
  }
  m->progress = p;
  int64_t invalid = 0;
  for (int k = 0; k < bus::kNumMsgKinds; ++k) invalid += bus::InvalidCount(bus::MsgKind(k));
  m->dropped_invalid = invalid;
  m->dropped_other = dropped_other_.load(std::memory_order_relaxed);
}

void Heartbeat::SetPaused(bool paused) {
  bus::MemberState s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (msg_.paused == paused) return;
    msg_.paused = paused;
    s = msg_.state;
  }
  Publish(s);  // at once: `uavloc status` and the acknowledgement follow
}

void Heartbeat::Ack(int64_t seq, bool ok, const std::string& note) {
  bus::MemberState s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    msg_.control_seq = seq;
    msg_.control_ok = ok;
    msg_.control_note = note.substr(0, bus::kMaxControlNote);
    s = msg_.state;
  }
  Publish(s);
}

void Heartbeat::SetState(bus::MemberState s) {
  bool changed;
  {
    std::lock_guard<std::mutex> lock(mu_);
    changed = msg_.state != s;
    msg_.state = s;
  }
  if (changed) Publish(s);  // announce transitions at once, not a period later
}

void Heartbeat::SetVersion(int64_t v) {
  std::lock_guard<std::mutex> lock(mu_);
  msg_.policy_version = v;
}

// ---------------------------------------------------------------- control
ControlWatch::ControlWatch(bus::Bus& bus)
    : reader_(bus.Reader<bus::ControlMsg>(bus::Topic::kControl)) {}

bool ControlWatch::Poll() {
  while (reader_->Take(&got_, 8) > 0) {
    for (const bus::ControlMsg& c : got_) {
      // STOP is idempotent, so it needs no ordering: a stray command with a
      // high seq from another operator must not make a later STOP a "repeat".
      if (c.command == bus::ControlCommand::kStop) {
        if (!stop_) stop_seq_ = c.seq;
        stop_ = true;
        continue;
      }
      // The latched sample comes again to every new reader and after each
      // rematch: carry out each seq once.
      if (std::find(seen_.begin(), seen_.end(), c.seq) != seen_.end()) continue;
      seen_.push_back(c.seq);
      pending_.push_back(c);
    }
  }
  return stop_;
}

bool ControlWatch::Next(bus::ControlMsg* out) {
  Poll();
  if (pending_.empty()) return false;
  *out = pending_.front();
  pending_.erase(pending_.begin());
  return true;
}

void WriteStop(bus::TopicWriter<bus::ControlMsg>& w, int64_t seq) {
  bus::ControlMsg m;
  m.seq = seq;
  m.command = bus::ControlCommand::kStop;
  w.Write(m);
}

void StopAndLinger(bus::Bus& bus, bus::TopicWriter<bus::ControlMsg>& w,
                   const bus::ReaderBase* members, std::chrono::seconds limit,
                   const std::function<void()>& drain, const std::function<bool()>& gone) {
  WriteStop(w, 1);
  const auto until = Clock::now() + limit;
  auto last_stop = Clock::now();
  while (Clock::now() < until) {
    drain();
    if (Clock::now() - last_stop > std::chrono::milliseconds(500)) {
      last_stop = Clock::now();
      WriteStop(w, 1);
    }
    if (gone()) break;
    bus.WaitAny({members}, std::chrono::milliseconds(100));
  }
}

// ---------------------------------------------------------------- logs
// The process's start as the nodes see it: the first call (main() calls
// Log() before it builds a node).
static Clock::time_point StartTime() {
  static const Clock::time_point start = Clock::now();
  return start;
}

int64_t MsSinceStart() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - StartTime()).count();
}

int RunNodeWork(const char* command, StopSignal* stop, const std::function<int()>& work) {
  int code = 1;
  try {
    code = work();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "uavloc %s: error: %s\n", command, e.what());
    std::fflush(stderr);
  }
  if (stop) stop->Finished(code);  // the node's DDS entities are destroyed next
  return code;
}

void Log(const std::string& message) {
  const double t = std::chrono::duration<double>(Clock::now() - StartTime()).count();
  // No process name: deploy/launch prefixes every line with it.
  std::fprintf(stderr, "+%.3fs %s\n", t, message.c_str());
  std::fflush(stderr);
}

void Latency::Add(double value) {
  ring_[size_t(count_ % int64_t(ring_.size()))] = value;
  ++count_;
}

double Latency::Percentile(double q) const {
  const size_t n = size_t(std::min<int64_t>(count_, int64_t(ring_.size())));
  if (n == 0) return 0;
  std::vector<double> v(ring_.begin(), ring_.begin() + ptrdiff_t(n));
  const size_t k = std::min(n - 1, size_t(q * double(n - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + ptrdiff_t(k), v.end());
  return v[k];
}

void EpisodeBatch::SendIf(bool due, bus::TopicWriter<bus::EpisodeStatsMsg>& w) {
  if (msg_.episodes.empty()) return;
  if (!due && msg_.episodes.size() < size_t(bus::kMaxEnvs)) return;
  w.Write(msg_);
  msg_.episodes.clear();
}

int64_t PeakRssKb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key) {
    if (key == "VmHWM:") {
      int64_t kb = -1;
      in >> kb;
      return kb;
    }
    std::getline(in, key);
  }
  return -1;
}

void LogPeakRss() { Log("peak RSS (VmHWM) " + std::to_string(PeakRssKb()) + " kB"); }

proto::Vendor ParseVendor(const std::string& s) {
  if (s == "fastdds" || s == "FASTDDS") return proto::FASTDDS;
  if (s == "cyclonedds" || s == "CYCLONEDDS") return proto::CYCLONEDDS;
  if (s == "inproc" || s == "INPROC") return proto::INPROC;
  throw std::invalid_argument("--vendor '" + s + "': allowed fastdds, cyclonedds, inproc");
}

}  // namespace uavloc::node
