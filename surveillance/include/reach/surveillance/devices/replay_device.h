// SPDX-License-Identifier: Apache-2.0
// Plays a recorded controller log (JSON lines, one per step: {"t", "camera": {"pan", "tilt",
// "zoom"}, "command", ...}, docs/hardware.md) back as a camera: each read_state() returns the
// next recorded camera state, and commands are accepted and counted. When the log runs out,
// read_state() throws DeviceError, as a camera that went away would.
#pragma once

#include <string>
#include <vector>

#include "reach/surveillance/devices/device_error.h"
#include "reach/surveillance/devices/ptz_device.h"

namespace reach::surveillance {

class ReplayPtzDevice final : public PtzDevice {
 public:
  /// Reads the whole log; throws IoError or DeviceError (file:line) if it is malformed.
  explicit ReplayPtzDevice(const std::string& path, PtzCapabilities capabilities = {});
  std::string name() const override { return "replay:" + path_; }
  void open() override { open_ = true; }
  void close() override { open_ = false; }
  bool is_open() const override { return open_; }
  PtzCapabilities capabilities() const override { return capabilities_; }
  PtzState read_state() override;
  void move_to(double, double, double, double = 0) override { ++commands_; }
  void set_velocity(double, double, double) override { ++commands_; }
  void stop() override { ++commands_; }
  std::size_t size() const { return states_.size(); }
  long commands() const { return commands_; }

 private:
  std::string path_;
  PtzCapabilities capabilities_;
  std::vector<PtzState> states_;
  std::size_t next_ = 0;
  bool open_ = false;
  long commands_ = 0;
};

}  // namespace reach::surveillance
