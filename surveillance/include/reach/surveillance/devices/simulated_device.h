// SPDX-License-Identifier: Apache-2.0
// A simulated PTZ camera: per-axis kinematics with speed limits, and the model's noise.
//
// Each axis is either moving towards a target at a bounded speed (move_to) or at a constant
// rate (set_velocity), within the capability ranges. A move_to lands at the target plus a draw
// of N(0, noise_sd^2) per axis (the camera model's w of paper eq. (9)), seeded. The clock is
// injectable, so the controller's tests run in virtual time; by default it is the steady clock.
// The kinematics are unit-agnostic: the Pelco-D simulator runs the same in degrees.
#pragma once

#include <array>
#include <functional>
#include <mutex>
#include <random>

#include "reach/surveillance/devices/device_error.h"
#include "reach/surveillance/devices/ptz_device.h"

namespace reach::surveillance {

/// Seconds since an arbitrary origin.
using DeviceClock = std::function<double()>;
DeviceClock steady_clock_seconds();

struct SimulatedDeviceOptions {
  PtzCapabilities capabilities;
  PtzState initial;
  std::array<double, 3> noise_sd{0, 0, 0};  ///< per axis, added where a move_to lands
  std::uint64_t seed = 1;
  DeviceClock clock;  ///< empty: the steady clock
  /// > 0: every call after this many throws DeviceError("... disconnected"), for tests.
  long fail_after_calls = 0;
};

class SimulatedPtzDevice final : public PtzDevice {
 public:
  explicit SimulatedPtzDevice(SimulatedDeviceOptions options = {});
  std::string name() const override { return "sim"; }
  void open() override;
  void close() override;
  void release() override;
  bool is_open() const override { return open_; }
  PtzCapabilities capabilities() const override { return options_.capabilities; }
  PtzState read_state() override;
  void move_to(double pan, double tilt, double zoom, double speed = 0) override;
  void set_velocity(double pan_rate, double tilt_rate, double zoom_rate) override;
  void stop() override;
  /// An absolute move with a speed per axis (0: that axis' maximum).
  void move_to_at(double pan, double tilt, double zoom, std::array<double, 3> speed);
  /// Commands received (move_to, set_velocity, stop), for tests.
  long commands() const { return commands_; }

 private:
  void advance();  // integrates the kinematics up to the clock's now
  void count_call();
  SimulatedDeviceOptions options_;
  std::mt19937_64 rng_;
  std::array<double, 3> position_{}, target_{}, rate_{};
  std::array<bool, 3> velocity_mode_{};
  double time_ = 0;
  bool open_ = false;
  long calls_ = 0, commands_ = 0;
  mutable std::mutex mutex_;  // the Pelco-D and ONVIF simulators serve from other threads
};

}  // namespace reach::surveillance
