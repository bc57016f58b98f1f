// SPDX-License-Identifier: Apache-2.0
// A Pelco-D camera over a byte stream (serial port, pty, or TCP serial server), and a Pelco-D
// camera simulator that answers on the other end of one.
//
// Positions use the extended commands: set-pan/set-tilt (hundredths of a degree), set-zoom
// (0..65535), and the queries 0x51/0x53/0x55, whose replies 0x59/0x5B/0x5D are awaited with a
// timeout and retried. The calibration maps model units (rad) to device degrees (pan, tilt) and
// zoom counts; its default is degrees = 180/pi * rad with zero 0 and sign +1 on both axes
// (the Pelco dome convention, tilt positive down, matches the model's).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "reach/surveillance/devices/byte_stream.h"
#include "reach/surveillance/devices/pelco_d.h"
#include "reach/surveillance/devices/simulated_device.h"

namespace reach::surveillance {

struct PelcoDOptions {
  std::uint8_t address = 1;
  PtzCalibration calibration = default_calibration();
  PtzCapabilities capabilities;  ///< model units
  std::chrono::milliseconds timeout{300};
  int retries = 2;  ///< further attempts after a query times out
  bool query_zoom = false;
  static PtzCalibration default_calibration();
};

class PelcoDDevice final : public PtzDevice {
 public:
  PelcoDDevice(std::unique_ptr<ByteStream> stream, PelcoDOptions options, std::string name);
  ~PelcoDDevice() override;
  std::string name() const override { return name_; }
  void open() override;
  void close() override;
  void release() override;
  bool is_open() const override { return stream_ != nullptr; }
  PtzCapabilities capabilities() const override;
  PtzState read_state() override;
  void move_to(double pan, double tilt, double zoom, double speed = 0) override;
  void set_velocity(double pan_rate, double tilt_rate, double zoom_rate) override;
  void stop() override;
  /// Retries spent on queries, for the log.
  long retries_used() const { return retries_used_; }

 private:
  void send(const pelco_d::Frame& f);
  std::uint16_t query(std::uint8_t opcode, std::uint8_t response);
  std::unique_ptr<ByteStream> stream_;
  PelcoDOptions options_;
  std::string name_;
  pelco_d::StreamParser parser_;
  long retries_used_ = 0;
};

/// Options of the simulated Pelco-D head (device units: degrees, degrees/s, zoom counts).
struct PelcoDSimulatorOptions {
  std::uint8_t address = 1;
  double max_pan_speed = 100, max_tilt_speed = 60;  ///< deg/s at speed byte 0x3F
  double initial_pan = 300, initial_tilt = 46;      ///< degrees
  /// Fault injection for tests: garbage bytes before every reply, replies written one byte at a
  /// time, and a hang-up after this many frames (0: never).
  bool garbage = false, split_writes = false;
  long hang_up_after_frames = 0;
  /// Ignore every n-th query (0: never), to exercise the client's retries.
  long drop_every_nth_query = 0;
};

/// A Pelco-D camera on the master end of a stream, served from its own thread.
class PelcoDSimulator {
 public:
  PelcoDSimulator(std::unique_ptr<FdStream> stream, PelcoDSimulatorOptions options);
  ~PelcoDSimulator();
  PelcoDSimulator(const PelcoDSimulator&) = delete;
  PelcoDSimulator& operator=(const PelcoDSimulator&) = delete;
  void stop();
  long frames_received() const { return frames_; }
  /// Every frame received for this address, in order (tests and `serve --log-frames` read it).
  std::vector<pelco_d::Frame> frames() const;
  /// Called with each frame received for this address, on the simulator's thread.
  void on_frame(std::function<void(const pelco_d::Frame&)> f);
  long bad_bytes() const { return bad_bytes_; }
  /// The head's position now (degrees, counts).
  PtzState state();

 private:
  void serve();
  void reply(std::uint8_t opcode, std::uint16_t data);
  std::unique_ptr<FdStream> stream_;
  PelcoDSimulatorOptions options_;
  SimulatedPtzDevice head_;
  std::atomic<bool> running_{true};
  std::atomic<long> frames_{0}, bad_bytes_{0};
  long queries_ = 0;
  std::array<double, 3> target_{};  // per-axis targets of absolute moves
  mutable std::mutex frames_mutex_;
  std::vector<pelco_d::Frame> received_;
  std::function<void(const pelco_d::Frame&)> on_frame_;
  std::thread thread_;
};

}  // namespace reach::surveillance
