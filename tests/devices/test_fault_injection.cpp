// SPDX-License-Identifier: Apache-2.0
// Fault injection between the controller and the simulated cameras (issue 28): for Pelco-D on a
// pty, a proxy stream that delays, drops, duplicates and corrupts bytes both ways, and cuts the
// link; for ONVIF, a TCP proxy on loopback that delays, corrupts and duplicates the bytes of
// requests and responses and cuts connections. Seeded. Over 200 runs per device, the invariants:
//   - no command outside the limits: every frame the controller wrote is a query, a velocity
//     move with speed bytes at most the limit's, or a stop (no absolute move: Pelco-D's carry no
//     speed), each with a valid checksum;
//   - the head stopped: the last frame the controller tried to write is a stop, and where that
//     stop reached the camera intact, the head is still within one command interval later;
//   - a summary written, whatever happened;
//   - no hang: each run ends within its deadline (steps, query timeouts and retries).
// About a minute of real time: run by ctest as devices.fault_injection (label heavy).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <fstream>
#include <mutex>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include "reach/builtin/builtin_types.h"
#include "reach/surveillance/devices/controller.h"
#include "reach/surveillance/devices/onvif_client.h"
#include "reach/surveillance/devices/onvif_simulator.h"
#include "reach/surveillance/devices/pelco_d_device.h"
#include "reach/surveillance/plugin.h"

using namespace reach;
using namespace reach::surveillance;
using namespace std::chrono_literals;

namespace {

struct FaultRecord {
  std::vector<std::uint8_t> written;  // what the controller wrote, before any fault
  std::vector<std::uint8_t> last_attempt;
  bool last_attempt_intact = false;  // the last write reached the camera unchanged
  bool cut = false;
  long faults = 0;
};

// A ByteStream that misbehaves, seeded: per write, drop / duplicate / corrupt / delay; per read,
// drop / corrupt / delay; and a cut after some writes (every call throws from then on).
class FaultyStream final : public ByteStream {
 public:
  FaultyStream(std::unique_ptr<ByteStream> inner, std::uint64_t seed,
               std::shared_ptr<FaultRecord> record)
      : inner_(std::move(inner)), rng_(seed), record_(std::move(record)) {
    std::uniform_real_distribution<double> u(0, 1);
    if (u(rng_) < 0.3) cut_after_ = std::uniform_int_distribution<long>(1, 25)(rng_);
  }
  void write(std::span<const std::uint8_t> bytes) override {
    auto& r = *record_;
    r.written.insert(r.written.end(), bytes.begin(), bytes.end());
    r.last_attempt.assign(bytes.begin(), bytes.end());
    r.last_attempt_intact = false;
    if (r.cut || (cut_after_ > 0 && ++writes_ > cut_after_)) {
      r.cut = true;
      throw DeviceError("fault proxy: the link is cut");
    }
    std::vector<std::uint8_t> out(bytes.begin(), bytes.end());
    const double p = uniform();
    if (p < 0.05) {  // dropped
      ++r.faults;
      return;
    }
    if (p < 0.10) {  // one byte corrupted
      ++r.faults;
      out[index(out.size())] ^= static_cast<std::uint8_t>(1 + rng_() % 255);
    } else if (p < 0.15) {  // delayed
      ++r.faults;
      std::this_thread::sleep_for(std::chrono::milliseconds(rng_() % 20));
    }
    inner_->write(out);
    if (p >= 0.15 && p < 0.20) {  // duplicated
      ++r.faults;
      inner_->write(out);
    }
    r.last_attempt_intact = p >= 0.10;
  }
  std::size_t read(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override {
    if (record_->cut) throw DeviceError("fault proxy: the link is cut");
    const std::size_t n = inner_->read(buffer, timeout);
    if (n == 0) return 0;
    const double p = uniform();
    if (p < 0.04) {  // the reply is lost
      ++record_->faults;
      return 0;
    }
    if (p < 0.08) {  // a byte of it corrupted
      ++record_->faults;
      buffer[index(n)] ^= static_cast<std::uint8_t>(1 + rng_() % 255);
    } else if (p < 0.12) {
      ++record_->faults;
      std::this_thread::sleep_for(std::chrono::milliseconds(rng_() % 20));
    }
    return n;
  }
  std::string name() const override { return "fault-proxy"; }

 private:
  double uniform() { return std::uniform_real_distribution<double>(0, 1)(rng_); }
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(rng_() % n); }
  std::unique_ptr<ByteStream> inner_;
  std::mt19937_64 rng_;
  std::shared_ptr<FaultRecord> record_;
  long cut_after_ = 0, writes_ = 0;
};

nlohmann::json fault_track() {
  std::ifstream in(std::string(REACH_SOURCE_DIR) + "/examples/surveillance/track_1.json");
  nlohmann::json j = nlohmann::json::parse(in);
  // Short steps, so that 200 runs take about a minute of real time (the faults, not the task,
  // are what is tested).
  j["objective"]["horizon"] = 3;
  j["surveillance"]["evader_model"]["dt"] = 0.04;
  j["surveillance"]["marginals"]["samples"] = 5000;
  return j;
}

}  // namespace

TEST_CASE("Fault injection: 200 seeded runs on a Pelco-D camera keep the invariants",
          "[.faults][devices][safety]") {
  ControllerOptions o;
  std::ostringstream log;
  o.log = &log;
  SurveillanceController controller(fault_track(), registry_with_plugin(), o);
  const PtzCapabilities caps = controller.grid_capabilities();
  const double dt = controller.dt();
  // Speed bytes: at most floor(max_speed / full_speed * 63) (both axes: 1 rad/s of 100 and 60
  // degrees/s).
  const auto cal = PelcoDOptions::default_calibration();
  const int max_pan_byte =
      static_cast<int>(std::floor(caps.max_speed[0] / cal.pan.full_speed * 63));
  const int max_tilt_byte =
      static_cast<int>(std::floor(caps.max_speed[1] / cal.tilt.full_speed * 63));
  const auto timeout = 40ms;
  const int retries = 1;
  long runs = 0, faulted = 0, completed = 0, cut = 0, stops_checked = 0, total_faults = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    INFO("seed " << seed);
    log.str("");
    Pty pty = open_pty();
    PelcoDSimulatorOptions so;
    const PtzState x0 = controller.initial_camera_state();
    so.initial_pan = x0.pan * 180 / M_PI + 360;
    so.initial_tilt = x0.tilt * 180 / M_PI;
    auto client = open_serial(pty.slave_path, 9600);
    PelcoDSimulator sim(std::move(pty.master), so);
    auto record = std::make_shared<FaultRecord>();
    PelcoDOptions po;
    po.capabilities = caps;
    po.timeout = timeout;
    po.retries = retries;
    PelcoDDevice camera(std::make_unique<FaultyStream>(std::move(client), seed, record), po,
                        "pelco-d:fault-proxy");
    camera.open();
    SimulatedEvaders evaders(controller.evader_model(), controller.evader_starts(), seed);
    const auto t0 = std::chrono::steady_clock::now();
    const RunReport r = controller.run(camera, evaders);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++runs;
    completed += r.completed ? 1 : 0;
    cut += record->cut ? 1 : 0;
    faulted += record->faults > 0 || record->cut ? 1 : 0;
    total_faults += record->faults;
    // No hang: N + 1 steps of dt, each with at most two queries of (retries + 1) timeouts, and
    // the proxy's delays (20 ms a call at most), with a second to spare.
    const double deadline =
        static_cast<double>(controller.horizon() + 1) * (dt + 2 * (retries + 1) * 0.040 + 0.2) +
        1.0;
    CHECK(seconds < deadline);
    // A summary, whatever happened.
    {
      std::istringstream in(log.str());
      std::string line, last;
      while (std::getline(in, line))
        last = line;
      REQUIRE(nlohmann::json::parse(last).contains("summary"));
    }
    // Every frame the controller wrote: valid, and within the limits.
    REQUIRE(record->written.size() % 7 == 0);
    for (std::size_t at = 0; at < record->written.size(); at += 7) {
      auto d = pelco_d::decode(std::span<const std::uint8_t>(record->written.data() + at, 7));
      REQUIRE(d);
      REQUIRE(d->checksum_valid);
      const auto& f = d->frame;
      const bool query = f.command2 == pelco_d::kQueryPan || f.command2 == pelco_d::kQueryTilt;
      const bool motion = (f.command2 & 1) == 0;
      REQUIRE((query || motion));
      if (motion) {
        CHECK(f.data1 <= max_pan_byte);
        CHECK(f.data2 <= max_tilt_byte);
      }
    }
    // The last frame the controller tried to send is a stop ...
    REQUIRE(record->last_attempt.size() == 7);
    auto last = pelco_d::decode(record->last_attempt);
    REQUIRE(last);
    CHECK(pelco_d::command_name(last->frame) == "stop");
    // ... and where it arrived intact, the head is still one command interval later.
    if (record->last_attempt_intact && !record->cut) {
      std::this_thread::sleep_for(std::chrono::duration<double>(dt));
      const PtzState a = sim.state();
      std::this_thread::sleep_for(20ms);
      const PtzState b = sim.state();
      CHECK(a.pan == b.pan);
      CHECK(a.tilt == b.tilt);
      ++stops_checked;
    }
  }
  std::printf(
      "fault injection (Pelco-D): %ld runs, %ld with faults (%ld faults, %ld cut links), "
      "%ld completed, %ld final stops checked on the head\n",
      runs, faulted, total_faults, cut, completed, stops_checked);
  CHECK(runs == 200);
  CHECK(faulted > 100);  // the proxy did its job
  CHECK(cut > 15);       // 30% of the runs draw a cut; it falls on the run in most of them
  CHECK(stops_checked > 50);
}

namespace {

// A TCP proxy on 127.0.0.1 in front of `upstream`, with seeded faults per relayed chunk: cut the
// connection (3%), delay up to 20 ms (5%), corrupt a byte (3%), duplicate the chunk (2%). It
// keeps every byte the client sent, before faults.
class TcpFaultProxy {
 public:
  TcpFaultProxy(int upstream, std::uint64_t seed) : upstream_(upstream), rng_(seed) {
    listen_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    REQUIRE(::bind(listen_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0);
    REQUIRE(::listen(listen_, 16) == 0);
    socklen_t len = sizeof a;
    ::getsockname(listen_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~TcpFaultProxy() {
    running_ = false;
    if (thread_.joinable()) thread_.join();
    ::close(listen_);
  }
  int port() const { return port_; }
  std::string client_bytes() {
    std::lock_guard lock(mutex_);
    return sent_;
  }
  long faults() const { return faults_; }
  long cuts() const { return cuts_; }

 private:
  struct Pair {
    int client, server;
  };
  int connect_upstream() const {
    const int s = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(upstream_));
    if (::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      ::close(s);
      return -1;
    }
    return s;
  }
  double uniform() { return std::uniform_real_distribution<double>(0, 1)(rng_); }
  // Relays one chunk from `from` to `to`; false if the pair is to be closed.
  bool relay(int from, int to, bool from_client) {
    char buf[16384];
    const ssize_t n = ::recv(from, buf, sizeof buf, 0);
    if (n <= 0) return false;
    if (from_client) {
      std::lock_guard lock(mutex_);
      sent_.append(buf, static_cast<std::size_t>(n));
    }
    // The first chunks (opening the device: date, capabilities, profiles, nodes, the move to
    // x_0) pass untouched, so that the faults fall on the run.
    const double p = ++chunks_ <= kQuietChunks ? 1.0 : uniform();
    if (p < 0.03) {
      ++faults_;
      ++cuts_;
      return false;
    }
    if (p < 0.08) {
      ++faults_;
      std::this_thread::sleep_for(std::chrono::milliseconds(rng_() % 20));
    } else if (p < 0.11) {
      ++faults_;
      buf[rng_() % static_cast<std::size_t>(n)] ^= static_cast<char>(1 + rng_() % 255);
    }
    if (::send(to, buf, static_cast<std::size_t>(n), MSG_NOSIGNAL) != n) return false;
    if (p >= 0.11 && p < 0.13) {
      ++faults_;
      (void)::send(to, buf, static_cast<std::size_t>(n), MSG_NOSIGNAL);
    }
    return true;
  }
  void serve() {
    std::vector<Pair> pairs;
    while (running_) {
      std::vector<pollfd> fds{{listen_, POLLIN, 0}};
      for (const auto& q : pairs) {
        fds.push_back({q.client, POLLIN, 0});
        fds.push_back({q.server, POLLIN, 0});
      }
      if (::poll(fds.data(), fds.size(), 20) <= 0) continue;
      std::vector<bool> close_pair(pairs.size(), false);
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        if (fds[1 + 2 * i].revents & (POLLIN | POLLHUP | POLLERR))
          close_pair[i] = close_pair[i] || !relay(pairs[i].client, pairs[i].server, true);
        if (!close_pair[i] && (fds[2 + 2 * i].revents & (POLLIN | POLLHUP | POLLERR)))
          close_pair[i] = !relay(pairs[i].server, pairs[i].client, false);
      }
      for (std::size_t i = pairs.size(); i-- > 0;)
        if (close_pair[i]) {
          ::close(pairs[i].client);
          ::close(pairs[i].server);
          pairs.erase(pairs.begin() + static_cast<std::ptrdiff_t>(i));
        }
      if (fds[0].revents & POLLIN) {
        const int c = ::accept4(listen_, nullptr, nullptr, SOCK_CLOEXEC);
        if (c < 0) continue;
        const int s = connect_upstream();
        if (s < 0) {
          ::close(c);
          continue;
        }
        pairs.push_back({c, s});
      }
    }
    for (const auto& q : pairs) {
      ::close(q.client);
      ::close(q.server);
    }
  }
  static constexpr long kQuietChunks = 10;
  int upstream_, listen_ = -1, port_ = 0;
  long chunks_ = 0;
  std::mt19937_64 rng_;
  std::atomic<bool> running_{true};
  std::mutex mutex_;
  std::string sent_;
  std::atomic<long> faults_{0}, cuts_{0};
  std::thread thread_;
};

}  // namespace

TEST_CASE("Fault injection: 200 seeded runs on an ONVIF camera keep the invariants",
          "[.faults][devices][safety][onvif]") {
  ControllerOptions o;
  std::ostringstream log;
  o.log = &log;
  SurveillanceController controller(fault_track(), registry_with_plugin(), o);
  const PtzCapabilities caps = controller.grid_capabilities();
  const double dt = controller.dt();
  onvif::SimulatorOptions so;
  so.password = "pw";
  onvif::Simulator sim(so);
  sim.start();
  const auto cal = onvif::DeviceOptions::default_calibration();
  // Each AbsoluteMove's position and speed, as the client wrote them (before the proxy).
  const std::regex position(
      R"re(<[a-z0-9]*:?Position><[a-z0-9]*:?PanTilt [^>]*x="([^"]*)" y="([^"]*)")re");
  const std::regex speed(
      R"re(<[a-z0-9]*:?Speed><[a-z0-9]*:?PanTilt [^>]*x="([^"]*)" y="([^"]*)")re");
  long runs = 0, faulted = 0, completed = 0, moves_checked = 0, stops_checked = 0;
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    INFO("seed " << seed);
    log.str("");
    TcpFaultProxy proxy(sim.port(), seed);
    onvif::DeviceOptions d;
    d.client.port = proxy.port();
    d.client.credentials = {"admin", "pw"};
    d.client.timeout = 300ms;
    d.capabilities = caps;
    onvif::OnvifPtzDevice camera(d);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      // Opening goes through the proxy too; a fault there is a refusal to start, not a run.
      camera.open();
      const PtzState x0 = controller.initial_camera_state();
      camera.move_to(x0.pan, x0.tilt, x0.zoom);
    } catch (const DeviceError&) {
      ++runs;
      ++faulted;
      continue;
    }
    SimulatedEvaders evaders(controller.evader_model(), controller.evader_starts(), seed);
    const RunReport r = controller.run(camera, evaders);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++runs;
    completed += r.completed ? 1 : 0;
    faulted += proxy.faults() > 0 ? 1 : 0;
    // No hang: each of the N + 1 steps may spend a few request timeouts.
    CHECK(seconds < static_cast<double>(controller.horizon() + 1) * (dt + 4 * 0.3) + 2.0);
    {
      std::istringstream in(log.str());
      std::string line, last;
      while (std::getline(in, line))
        last = line;
      REQUIRE(nlohmann::json::parse(last).contains("summary"));
    }
    // Every AbsoluteMove the client sent: inside the grid's limits, at a speed within max_speed.
    const std::string sent = proxy.client_bytes();
    for (auto it = std::sregex_iterator(sent.begin(), sent.end(), position);
         it != std::sregex_iterator(); ++it) {
      const double pan = cal.pan.to_model(std::stod((*it)[1])),
                   tilt = cal.tilt.to_model(std::stod((*it)[2]));
      CHECK((pan >= caps.min[0] - 1e-9 && pan <= caps.max[0] + 1e-9));
      CHECK((tilt >= caps.min[1] - 1e-9 && tilt <= caps.max[1] + 1e-9));
      ++moves_checked;
    }
    for (auto it = std::sregex_iterator(sent.begin(), sent.end(), speed);
         it != std::sregex_iterator(); ++it) {
      CHECK(std::stod((*it)[1]) * cal.pan.full_speed <= caps.max_speed[0] + 1e-9);
      CHECK(std::stod((*it)[2]) * cal.tilt.full_speed <= caps.max_speed[1] + 1e-9);
    }
    // Stopped: if the final Stop got through (no "could not stop"), the head is still one
    // command interval later.
    if (r.stop_reason.find("could not stop") == std::string::npos) {
      std::this_thread::sleep_for(std::chrono::duration<double>(dt));
      const PtzState a = sim.state();
      std::this_thread::sleep_for(20ms);
      const PtzState b = sim.state();
      CHECK(a.pan == b.pan);
      CHECK(a.tilt == b.tilt);
      ++stops_checked;
    }
    camera.release();
  }
  std::printf(
      "fault injection (ONVIF): %ld runs, %ld with faults, %ld completed, %ld moves "
      "checked, %ld final stops checked on the head\n",
      runs, faulted, completed, moves_checked, stops_checked);
  CHECK(runs == 200);
  CHECK(faulted > 50);
  CHECK(moves_checked > 200);
  CHECK(stops_checked > 50);
}
