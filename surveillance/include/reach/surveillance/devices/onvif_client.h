// SPDX-License-Identifier: Apache-2.0
// An ONVIF PTZ client (SOAP 1.2 over HTTP, libcurl), and the PtzDevice on top of it.
//
// Connecting follows what real clients do: GetSystemDateAndTime first (unauthenticated; the
// offset to the device's clock goes into every WS-Security Created time, since devices refuse
// skewed timestamps), then GetCapabilities for the PTZ service's address, GetProfiles for a
// profile with a PTZ configuration, GetNodes for the spaces and their ranges. The host of an
// advertised XAddr is ignored (devices often advertise an address that is not the one we reached:
// preserve_address); only its path is used. Requests carry a WS-Security UsernameToken with
// PasswordDigest; a 401 with a Digest challenge is answered by libcurl (MD5 or SHA-256).
#pragma once

#include <array>
#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "reach/surveillance/devices/onvif_auth.h"
#include "reach/surveillance/devices/onvif_messages.h"
#include "reach/surveillance/devices/ptz_device.h"

namespace reach::surveillance::onvif {

struct ClientOptions {
  std::string host = "127.0.0.1";
  int port = 80;
  std::string device_path = "/onvif/device_service";
  Credentials credentials;
  std::chrono::milliseconds timeout{3000};
  bool preserve_address = true;
};

class Client {
 public:
  explicit Client(ClientOptions options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  /// The device's UTC clock; also records the offset used for WS-Security timestamps.
  std::chrono::system_clock::time_point get_system_date_and_time();
  std::vector<ServiceAddress> get_services();
  /// The PTZ service's XAddr from GetCapabilities ("" if the device has none).
  std::string get_capabilities_ptz();
  std::vector<Profile> get_profiles();
  std::vector<PtzNode> get_nodes();
  std::vector<PtzConfiguration> get_configurations();
  /// `speed`: generic speeds (pan x, tilt y, zoom), each in [0, 1].
  void absolute_move(const std::string& profile, double pan, double tilt, double zoom,
                     std::optional<std::array<double, 3>> speed = std::nullopt);
  void relative_move(const std::string& profile, double pan, double tilt, double zoom);
  /// Velocities in the generic velocity space; the device stops after `timeout_s` by itself.
  void continuous_move(const std::string& profile, double pan, double tilt, double zoom,
                       std::optional<double> timeout_s = std::nullopt);
  void stop(const std::string& profile);
  PtzStatus get_status(const std::string& profile);

  /// Device clock minus local clock (seconds).
  double clock_offset() const { return clock_offset_; }
  /// Uses this path for PTZ requests (from an XAddr; the host part is ignored if preserve_address).
  void set_ptz_address(const std::string& xaddr);
  const ClientOptions& options() const { return options_; }
  /// The last HTTP status (for tests and messages).

 private:
  XmlDocument call(const std::string& path, const char* service_ns, const std::string& op,
                   const XmlElement& body, bool authenticate);
  ClientOptions options_;
  std::string ptz_path_;
  double clock_offset_ = 0;
  long last_status_ = 0;
  bool http_digest_ = false;  // the device demanded HTTP Digest
  void* curl_ = nullptr;
};

/// The PtzDevice over an ONVIF camera. Calibration maps model units to the generic spaces:
/// generic = zero + sign * scale * model. The default suits the project's simulator and many
/// domes (pan +-pi over [-1, 1], tilt down positive over [-pi/2, pi/2] as y = -1..1, zoom 1..2
/// over [0, 1]); docs/hardware.md shows how to measure a real camera's.
struct DeviceOptions {
  ClientOptions client;
  PtzCalibration calibration = default_calibration();
  PtzCapabilities capabilities;     ///< model units; intersected with the node's ranges
  double velocity_timeout_s = 1.0;  ///< ContinuousMove's Timeout: a watchdog if we die
  static PtzCalibration default_calibration();
};

class OnvifPtzDevice final : public PtzDevice {
 public:
  explicit OnvifPtzDevice(DeviceOptions options);
  ~OnvifPtzDevice() override;
  std::string name() const override;
  void open() override;
  void close() override;
  void release() override;
  bool is_open() const override { return client_ != nullptr; }
  PtzCapabilities capabilities() const override { return options_.capabilities; }
  PtzState read_state() override;
  void move_to(double pan, double tilt, double zoom, double speed = 0) override;
  void set_velocity(double pan_rate, double tilt_rate, double zoom_rate) override;
  void stop() override;
  const PtzNode& node() const { return node_; }
  const std::string& profile() const { return profile_; }

 private:
  Client& client();
  DeviceOptions options_;
  std::unique_ptr<Client> client_;
  std::string profile_;
  PtzNode node_;
};

}  // namespace reach::surveillance::onvif
