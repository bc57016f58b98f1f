// SPDX-License-Identifier: Apache-2.0
// An ONVIF PTZ camera simulator on loopback (cpp-httplib server, libxml2 parsing), stateful:
// AbsoluteMove, RelativeMove and ContinuousMove (with its Timeout) move a simulated head, and
// GetStatus reports where it is. It answers the device, media and PTZ operations a client needs
// to connect (GetSystemDateAndTime, GetServices, GetCapabilities, GetProfiles, GetVideoSources,
// GetNodes, GetNode, GetConfigurations, GetConfiguration, GetConfigurationOptions,
// GetServiceCapabilities, AbsoluteMove, RelativeMove, ContinuousMove, Stop, GetStatus).
//
// Authentication: every operation but GetSystemDateAndTime needs a WS-Security UsernameToken
// whose PasswordDigest matches, whose Created time is within `skew_tolerance_s` of the
// simulator's clock, and whose nonce has not been seen before in that window (no replays). With
// `http_digest` the request must also carry a valid HTTP Digest Authorization (SHA-256 or MD5
// offered, qop=auth). A bad or missing credential gets HTTP 400 (401 for HTTP Digest) and a SOAP
// fault ter:NotAuthorized, and never moves the head.
//
// Positions are in the generic spaces: pan x in [-1, 1] (= -180..180 degrees), tilt y in [-1, 1]
// (= 90 degrees up..90 degrees down, y growing upwards; the head stops at 20 degrees up), zoom in
// [0, 1].
#pragma once

#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "reach/surveillance/devices/device_error.h"
#include "reach/surveillance/devices/onvif_messages.h"
#include "reach/surveillance/devices/ptz_device.h"
#include "reach/surveillance/devices/simulated_device.h"

namespace reach::surveillance::onvif {

struct SimulatorOptions {
  std::string host = "127.0.0.1";
  int port = 0;  ///< 0: any free port (see Simulator::port())
  std::string user = "admin", password;
  double skew_tolerance_s = 5;
  bool http_digest = false;
  /// The simulator's clock minus the real one, to test that clients apply the offset.
  double clock_offset_s = 0;
  /// Head speeds in generic units per second (0.5 = 90 degrees/s of pan).
  double pan_speed = 0.5, tilt_speed = 0.5, zoom_speed = 0.5;
  double initial_pan = -1.0 / 3, initial_tilt = -0.51, initial_zoom = 0;
  /// > 0: after this many requests the server goes away (a lost connection, for tests).
  long stop_after_requests = 0;
};

class Simulator {
 public:
  explicit Simulator(SimulatorOptions options);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;
  /// Binds and starts serving; throws DeviceError if the address cannot be bound.
  void start();
  void stop();
  int port() const { return port_; }
  /// The head now, in generic units.
  PtzState state();
  long requests() const { return requests_; }
  long refused() const { return refused_; }
  long moves() const { return moves_; }
  /// One request, as the HTTP server hands it over (public for tests and tests/fuzz/): the
  /// reply body, its HTTP `status`, and a WWW-Authenticate challenge if one is due.
  std::string handle(const std::string& body, const std::string& authorization,
                     const std::string& method, const std::string& path, int& status,
                     std::string& www_authenticate);

 private:
  struct Impl;
  // The parts of handle(): authentication, the moves, the status.
  void check_http_digest(const std::string& authorization, const std::string& method,
                         const std::string& path, double now, std::string& www);
  void check_ws_security(const XmlDocument& doc, double now);
  void move(const std::string& op, const XmlDocument::Node& content);
  void reply_status(XmlElement& reply, double now);
  SimulatorOptions options_;
  std::unique_ptr<Impl> impl_;
  SimulatedPtzDevice head_;
  std::mutex mutex_;
  std::map<std::string, double> seen_nonces_;  // nonce -> time seen (device clock)
  struct DigestNonce {
    double issued = 0;  // device clock
    long last_nc = 0;   // the highest nonce count accepted
  };
  static constexpr double kDigestNonceLife = 300;
  static constexpr std::size_t kMaxDigestNonces = 1024;
  void issue_digest_nonce(const std::string& nonce, double now);
  std::map<std::string, DigestNonce> digest_nonces_;
  std::atomic<long> requests_{0}, refused_{0}, moves_{0};
  std::atomic<bool> running_{false};
  double velocity_deadline_ = -1;  // steady seconds; < 0: none
  int port_ = 0;
  std::thread server_thread_, ticker_;
};

}  // namespace reach::surveillance::onvif
