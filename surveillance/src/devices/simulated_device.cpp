// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/devices/simulated_device.h"
#include "reach/surveillance/devices/device_error.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace reach::surveillance {

double PtzCapabilities::clamp(PtzAxis a, double v) const {
  const auto i = static_cast<std::size_t>(a);
  return std::clamp(v, min[i], max[i]);
}

DeviceClock steady_clock_seconds() {
  return [] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  };
}

SimulatedPtzDevice::SimulatedPtzDevice(SimulatedDeviceOptions options)
    : options_(std::move(options)), rng_(options_.seed) {
  if (!options_.clock) options_.clock = steady_clock_seconds();
  const auto& c = options_.capabilities;
  for (std::size_t i = 0; i < 3; ++i)
    if (!(c.min[i] <= c.max[i]) || !(c.max_speed[i] >= 0))
      throw DeviceError("simulated camera: axis " + std::to_string(i) +
                        " needs min <= max and a speed >= 0");
  position_ = {c.clamp(PtzAxis::Pan, options_.initial.pan),
               c.clamp(PtzAxis::Tilt, options_.initial.tilt),
               c.clamp(PtzAxis::Zoom, options_.initial.zoom)};
  target_ = position_;
}

void SimulatedPtzDevice::count_call() {
  if (!open_) throw DeviceError("sim: the device is not open");
  ++calls_;
  if (options_.fail_after_calls > 0 && calls_ > options_.fail_after_calls) {
    open_ = false;
    throw DeviceError("sim: the camera disconnected (after " +
                      std::to_string(options_.fail_after_calls) + " calls, as configured)");
  }
}

void SimulatedPtzDevice::open() {
  std::lock_guard lock(mutex_);
  open_ = true;
  time_ = options_.clock();
}

void SimulatedPtzDevice::close() {
  std::lock_guard lock(mutex_);
  if (!open_) return;
  advance();
  rate_ = {0, 0, 0};
  target_ = position_;
  open_ = false;
}

void SimulatedPtzDevice::release() {
  std::lock_guard lock(mutex_);
  open_ = false;  // the head keeps its motion
}

void SimulatedPtzDevice::advance() {
  const double now = options_.clock();
  const double dt = std::max(0.0, now - time_);
  time_ = std::max(time_, now);
  const auto& c = options_.capabilities;
  for (std::size_t i = 0; i < 3; ++i) {
    if (velocity_mode_[i]) {
      position_[i] = std::clamp(position_[i] + rate_[i] * dt, c.min[i], c.max[i]);
    } else {
      const double step = rate_[i] * dt, gap = target_[i] - position_[i];
      position_[i] = std::abs(gap) <= step ? target_[i] : position_[i] + std::copysign(step, gap);
    }
  }
}

PtzState SimulatedPtzDevice::read_state() {
  std::lock_guard lock(mutex_);
  count_call();
  advance();
  PtzState s{position_[0], position_[1], position_[2], time_, false, false};
  for (std::size_t i = 0; i < 3; ++i)
    s.moving = s.moving || (velocity_mode_[i] ? rate_[i] != 0 : position_[i] != target_[i]);
  return s;
}

void SimulatedPtzDevice::move_to(double pan, double tilt, double zoom, double speed) {
  move_to_at(pan, tilt, zoom, {speed, speed, speed});
}

void SimulatedPtzDevice::move_to_at(double pan, double tilt, double zoom,
                                    std::array<double, 3> speed) {
  std::lock_guard lock(mutex_);
  count_call();
  advance();
  ++commands_;
  const auto& c = options_.capabilities;
  const std::array<double, 3> want{pan, tilt, zoom};
  for (std::size_t i = 0; i < 3; ++i) {
    double t = want[i];
    if (options_.noise_sd[i] > 0)
      t += std::normal_distribution<double>(0, options_.noise_sd[i])(rng_);
    target_[i] = std::clamp(t, c.min[i], c.max[i]);
    velocity_mode_[i] = false;
    rate_[i] = speed[i] > 0 ? std::min(speed[i], c.max_speed[i]) : c.max_speed[i];
    if (rate_[i] == 0) position_[i] = target_[i];  // no speed limit given: instantaneous
  }
}

void SimulatedPtzDevice::set_velocity(double pan_rate, double tilt_rate, double zoom_rate) {
  std::lock_guard lock(mutex_);
  count_call();
  advance();
  ++commands_;
  const auto& c = options_.capabilities;
  const std::array<double, 3> want{pan_rate, tilt_rate, zoom_rate};
  for (std::size_t i = 0; i < 3; ++i) {
    velocity_mode_[i] = true;
    rate_[i] = std::clamp(want[i], -c.max_speed[i], c.max_speed[i]);
  }
}

void SimulatedPtzDevice::stop() {
  std::lock_guard lock(mutex_);
  count_call();
  advance();
  ++commands_;
  for (std::size_t i = 0; i < 3; ++i) {
    velocity_mode_[i] = true;
    rate_[i] = 0;
  }
  target_ = position_;
}

}  // namespace reach::surveillance
