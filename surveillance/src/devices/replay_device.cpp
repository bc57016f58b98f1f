// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/devices/replay_device.h"
#include "reach/surveillance/devices/device_error.h"

#include <fstream>

#include <nlohmann/json.hpp>

namespace reach::surveillance {

ReplayPtzDevice::ReplayPtzDevice(const std::string& path, PtzCapabilities capabilities)
    : path_(path), capabilities_(capabilities) {
  std::ifstream in(path);
  if (!in) throw DeviceError("replay: cannot read the log " + path);
  std::string line;
  for (long n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    try {
      const auto j = nlohmann::json::parse(line);
      if (!j.contains("camera")) continue;  // header and summary lines
      const auto& c = j.at("camera");
      PtzState s;
      s.pan = c.at("pan").get<double>();
      s.tilt = c.at("tilt").get<double>();
      s.zoom = c.value("zoom", 1.0);
      s.moving = c.value("moving", false);
      s.estimated = c.value("estimated", false);
      s.time = j.value("t", 0.0);
      states_.push_back(s);
    } catch (const nlohmann::json::exception& e) {
      throw DeviceError(path + ":" + std::to_string(n) +
                        ": not a log line with \"camera\": {\"pan\", \"tilt\"} (" + e.what() + ")");
    }
  }
  if (states_.empty()) throw DeviceError(path + ": the log has no camera states");
}

PtzState ReplayPtzDevice::read_state() {
  if (!open_) throw DeviceError(name() + ": the device is not open");
  if (next_ >= states_.size())
    throw DeviceError(name() + ": the log ended after " + std::to_string(states_.size()) +
                      " states");
  return states_[next_++];
}

}  // namespace reach::surveillance
