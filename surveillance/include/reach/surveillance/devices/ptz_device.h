// SPDX-License-Identifier: Apache-2.0
// A pan-tilt-zoom camera, as the controller sees it: in the model's units and conventions.
//
// Units: pan and tilt in radians (the surveillance model's convention: pan about the world z
// axis, 0 along +x; tilt positive looking down), zoom as the model's zoom factor (1 = the focal
// length lambda_1). A device's own units (Pelco-D hundredths of a degree, ONVIF generic spaces)
// are mapped by its PtzCalibration. Every implementation (simulated, replay, Pelco-D, ONVIF) is
// non-copyable, reports failures as DeviceError, and must leave the camera stopped when closed.
#pragma once

#include <array>
#include <string>

#include "reach/core/error.h"
#include "reach/surveillance/devices/device_error.h"

namespace reach::surveillance {

enum class PtzAxis { Pan = 0, Tilt = 1, Zoom = 2 };

/// One measurement of the camera. `time` is seconds on the device's clock (steady, from an
/// arbitrary origin); `estimated` marks a state the device predicted rather than measured (a
/// Pelco-D head without position feedback, say).
struct PtzState {
  double pan = 0, tilt = 0, zoom = 1;
  double time = 0;
  bool moving = false;
  bool estimated = false;
};

/// Ranges and speed limits per axis, in model units (rad, rad/s; zoom factor, per second).
struct PtzCapabilities {
  std::array<double, 3> min{-3.14159265358979, -0.5, 1}, max{3.14159265358979, 1.5708, 1};
  std::array<double, 3> max_speed{1.0, 1.0, 0};
  bool absolute_moves = true;     ///< move_to is supported
  bool position_feedback = true;  ///< read_state measures (false: it estimates)
  /// move_to's speed reaches the wire (false: Pelco-D, whose absolute moves run at the head's
  /// own speed; the safety layer then runs them as velocity moves).
  bool speed_on_wire = true;
  double clamp(PtzAxis a, double v) const;
};

/// device = zero + sign * scale * model, per axis (so model = (device - zero) / (sign * scale)).
/// `full_speed` is the axis' speed in model units per second at the protocol's full-speed
/// command (ONVIF generic speed 1, Pelco-D speed byte 0x3F): what a speed on the wire is a
/// fraction of. Measure it on your camera; 0: unknown (speeds cannot be sent).
struct AxisCalibration {
  double zero = 0, sign = 1, scale = 1;
  double full_speed = 0;
  double to_device(double model) const { return zero + sign * scale * model; }
  double to_model(double device) const { return (device - zero) / (sign * scale); }
};
struct PtzCalibration {
  AxisCalibration pan, tilt, zoom;
  const AxisCalibration& axis(PtzAxis a) const {
    return a == PtzAxis::Pan ? pan : a == PtzAxis::Tilt ? tilt : zoom;
  }
};

class PtzDevice {
 public:
  PtzDevice() = default;
  PtzDevice(const PtzDevice&) = delete;
  PtzDevice& operator=(const PtzDevice&) = delete;
  virtual ~PtzDevice() = default;

  /// A short description for logs ("pelco-d:/dev/ttyUSB0@2400#1"); never contains credentials.
  virtual std::string name() const = 0;
  virtual void open() = 0;
  /// Stops the camera (best effort) and releases the connection. Idempotent.
  virtual void close() = 0;
  /// Releases the connection and leaves the camera as it is (moving, if it was): for tools that
  /// only read (`reach-ptz status` while a patrol runs). The default closes.
  virtual void release() { close(); }
  virtual bool is_open() const = 0;
  virtual PtzCapabilities capabilities() const = 0;
  virtual PtzState read_state() = 0;
  /// Starts an absolute move; `speed` (rad/s, per axis; 0 = the device's maximum) bounds it.
  virtual void move_to(double pan, double tilt, double zoom, double speed = 0) = 0;
  /// Continuous motion (rad/s, zoom factor per second); 0 stops that axis.
  virtual void set_velocity(double pan_rate, double tilt_rate, double zoom_rate) = 0;
  virtual void stop() = 0;
};

}  // namespace reach::surveillance
