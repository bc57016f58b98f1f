// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/devices/pelco_d_device.h"
#include "reach/surveillance/devices/device_error.h"

#include <algorithm>
#include <cmath>

namespace reach::surveillance {

using namespace std::chrono_literals;

PtzCalibration PelcoDOptions::default_calibration() {
  PtzCalibration c;
  c.pan.scale = c.tilt.scale = 180.0 / M_PI;
  // A typical dome's speeds at byte 0x3F (and the simulator's): 100 and 60 degrees/s.
  c.pan.full_speed = 100 * M_PI / 180;
  c.tilt.full_speed = 60 * M_PI / 180;
  c.zoom = {0, 1, 1};
  return c;
}

PelcoDDevice::PelcoDDevice(std::unique_ptr<ByteStream> stream, PelcoDOptions options,
                           std::string name)
    : stream_(std::move(stream)), options_(std::move(options)), name_(std::move(name)) {}

PelcoDDevice::~PelcoDDevice() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() already tried to stop the camera
  }
}

void PelcoDDevice::open() {
  if (!stream_) throw DeviceError(name_ + ": closed");
}

void PelcoDDevice::close() {
  if (!stream_) return;
  try {
    send(pelco_d::stop(options_.address));
  } catch (const DeviceError&) {  // the link is gone: nothing more to tell the camera
  }
  stream_.reset();
}

void PelcoDDevice::release() {
  stream_.reset();  // no stop: the camera goes on with what it was doing
}

PtzCapabilities PelcoDDevice::capabilities() const {
  PtzCapabilities c = options_.capabilities;
  c.speed_on_wire = false;  // absolute moves (0x4B, 0x4D) carry no speed
  return c;
}

void PelcoDDevice::send(const pelco_d::Frame& f) {
  if (!stream_) throw DeviceError(name_ + ": the device is not open");
  const auto bytes = pelco_d::encode(f);
  stream_->write(bytes);
}

std::uint16_t PelcoDDevice::query(std::uint8_t opcode, std::uint8_t response) {
  for (int attempt = 0; attempt <= options_.retries; ++attempt) {
    if (attempt > 0) ++retries_used_;
    send(pelco_d::extended(options_.address, opcode, 0));
    const auto deadline = std::chrono::steady_clock::now() + options_.timeout;
    std::uint8_t buf[64];
    while (true) {
      while (auto f = parser_.next())
        if (f->address == options_.address && f->command2 == response) return f->data();
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now());
      if (left <= 0ms) break;
      const std::size_t n = stream_->read(buf, left);
      parser_.feed(std::span<const std::uint8_t>(buf, n));
    }
  }
  throw DeviceError(name_ + ": no reply to " +
                    pelco_d::command_name(pelco_d::extended(options_.address, opcode, 0)) +
                    " within " + std::to_string(options_.timeout.count()) + " ms, " +
                    std::to_string(options_.retries + 1) + " attempts");
}

PtzState PelcoDDevice::read_state() {
  const auto& c = options_.calibration;
  PtzState s;
  s.pan = c.pan.to_model(pelco_d::degrees_from(query(pelco_d::kQueryPan, pelco_d::kPanResponse)));
  // Tilt: 0 = horizon, down positive; above the horizon is 36000 - t, i.e. negative degrees.
  s.tilt =
      c.tilt.to_model(pelco_d::degrees_from(query(pelco_d::kQueryTilt, pelco_d::kTiltResponse)));
  s.zoom = options_.query_zoom ? c.zoom.to_model(query(pelco_d::kQueryZoom, pelco_d::kZoomResponse))
                               : options_.capabilities.min[2];
  s.time =
      std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  return s;
}

void PelcoDDevice::move_to(double pan, double tilt, double zoom, double) {
  const auto& c = options_.calibration;
  const auto& caps = options_.capabilities;
  // Refused, not clamped: the encoder throws on non-finite or absurd angles as well.
  for (int i = 0; i < 3; ++i) {
    const double v = i == 0 ? pan : i == 1 ? tilt : zoom;
    const auto a = static_cast<std::size_t>(i);
    if (!(v >= caps.min[a] && v <= caps.max[a]))
      throw DeviceError(name_ + ": refused a move to " +
                        (i == 0   ? "pan "
                         : i == 1 ? "tilt "
                                  : "zoom ") +
                        std::to_string(v) + ", outside the device's range");
  }
  // Both frames are encoded before either is sent, so that a refused tilt sends no pan.
  const auto pan_frame = pelco_d::extended(options_.address, pelco_d::kSetPan,
                                           pelco_d::centidegrees(c.pan.to_device(pan)));
  const auto tilt_frame = pelco_d::extended(options_.address, pelco_d::kSetTilt,
                                            pelco_d::centidegrees(c.tilt.to_device(tilt)));
  send(pan_frame);
  send(tilt_frame);
  if (options_.query_zoom) {
    const double counts = c.zoom.to_device(zoom);
    if (!(counts >= 0 && counts <= 65535))
      throw DeviceError(name_ + ": refused zoom counts " + std::to_string(counts));
    send(pelco_d::extended(options_.address, pelco_d::kSetZoom,
                           static_cast<std::uint16_t>(std::lround(counts))));
  }
}

void PelcoDDevice::set_velocity(double pan_rate, double tilt_rate, double zoom_rate) {
  const auto& caps = options_.capabilities;
  const auto& c = options_.calibration;
  // The speed byte is linear in the rate here; real heads are not (docs/hardware.md).
  // Byte 0x3F is the calibration's full speed. Rounded down, so the head is never faster than
  // asked; a rate too slow for byte 1 still moves at byte 1 (the slowest the protocol has).
  auto speed_byte = [&](double rate, double full) -> std::uint8_t {
    if (!std::isfinite(rate) || !(full > 0))
      throw DeviceError(name_ + ": refused a rate of " + std::to_string(rate) +
                        " (the calibration's full_speed is " + std::to_string(full) + ")");
    if (rate == 0) return 0;
    return static_cast<std::uint8_t>(
        std::clamp(static_cast<long>(std::floor(std::abs(rate) / full * 0x3F)), 1L, 0x3FL));
  };
  (void)caps;
  std::uint8_t dirs = 0;
  // Directions in device terms: the calibration's sign decides which way is "right"/"down".
  const double pan_dev = c.pan.sign * pan_rate, tilt_dev = c.tilt.sign * tilt_rate;
  if (pan_dev > 0) dirs |= pelco_d::kPanRight;
  if (pan_dev < 0) dirs |= pelco_d::kPanLeft;
  if (tilt_dev > 0) dirs |= pelco_d::kTiltDown;
  if (tilt_dev < 0) dirs |= pelco_d::kTiltUp;
  if (zoom_rate > 0) dirs |= pelco_d::kZoomTele;
  if (zoom_rate < 0) dirs |= pelco_d::kZoomWide;
  if (!std::isfinite(zoom_rate)) throw DeviceError(name_ + ": refused a non-finite zoom rate");
  send(pelco_d::motion(options_.address, dirs, speed_byte(pan_rate, c.pan.full_speed),
                       speed_byte(tilt_rate, c.tilt.full_speed)));
}

void PelcoDDevice::stop() {
  send(pelco_d::stop(options_.address));
}

// ---- simulator ----

namespace {
SimulatedDeviceOptions head_options(const PelcoDSimulatorOptions& o) {
  SimulatedDeviceOptions h;
  // Device units: pan is continuous here (a real head wraps at 360: we keep [-360, 720] so a
  // target reached across 0 stays on the short side), tilt -15..90 degrees, zoom 0..65535.
  h.capabilities.min = {-360, -15, 0};
  h.capabilities.max = {720, 90, 65535};
  h.capabilities.max_speed = {o.max_pan_speed, o.max_tilt_speed, 20000};
  h.initial = {o.initial_pan, o.initial_tilt, 0, 0, false, false};
  return h;
}
}  // namespace

PelcoDSimulator::PelcoDSimulator(std::unique_ptr<FdStream> stream, PelcoDSimulatorOptions options)
    : stream_(std::move(stream)), options_(options), head_(head_options(options)) {
  head_.open();
  target_ = {options.initial_pan, options.initial_tilt, 0};
  thread_ = std::thread([this] { serve(); });
}

PelcoDSimulator::~PelcoDSimulator() {
  stop();
}

void PelcoDSimulator::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

std::vector<pelco_d::Frame> PelcoDSimulator::frames() const {
  std::lock_guard lock(frames_mutex_);
  return received_;
}

void PelcoDSimulator::on_frame(std::function<void(const pelco_d::Frame&)> f) {
  std::lock_guard lock(frames_mutex_);
  on_frame_ = std::move(f);
}

PtzState PelcoDSimulator::state() {
  PtzState s = head_.read_state();
  s.pan = std::fmod(std::fmod(s.pan, 360.0) + 360.0, 360.0);
  return s;
}

void PelcoDSimulator::reply(std::uint8_t opcode, std::uint16_t data) {
  std::vector<std::uint8_t> out;
  if (options_.garbage) out = {0x00, 0xFF, 0x13, 0xFF, 0xFF, 0x7E};  // noise, false syncs
  const auto frame = pelco_d::encode(pelco_d::extended(options_.address, opcode, data));
  out.insert(out.end(), frame.begin(), frame.end());
  if (options_.split_writes) {
    for (std::uint8_t b : out) {
      stream_->write(std::span<const std::uint8_t>(&b, 1));
      std::this_thread::sleep_for(1ms);
    }
  } else {
    stream_->write(out);
  }
}

void PelcoDSimulator::serve() {
  pelco_d::StreamParser parser;
  std::uint8_t buf[256];
  while (running_) {
    std::size_t n = 0;
    try {
      n = stream_->read(buf, 20ms);
    } catch (const DeviceError&) {
      // No client on the pty's other end (yet, or any more): wait for one.
      std::this_thread::sleep_for(20ms);
      continue;
    }
    parser.feed(std::span<const std::uint8_t>(buf, n));
    while (auto f = parser.next()) {
      bad_bytes_ = static_cast<long>(parser.discarded());
      if (f->address != options_.address) continue;
      ++frames_;
      {
        std::lock_guard lock(frames_mutex_);
        received_.push_back(*f);
        if (on_frame_) on_frame_(*f);
      }
      if (options_.hang_up_after_frames > 0 && frames_ > options_.hang_up_after_frames) {
        running_ = false;
        stream_.reset();  // the client sees a hang-up
        return;
      }
      try {
        const double deg = pelco_d::degrees_from(f->data());
        PtzState s = head_.read_state();
        // Absolute moves set one axis' target each; the others keep theirs (set-pan then
        // set-tilt arrive back to back).
        if (!s.moving) target_ = {s.pan, s.tilt, s.zoom};
        switch (f->command2) {
          case pelco_d::kSetPan:
            // Take the short way round from where the head is.
            target_[0] = s.pan + std::remainder(deg - s.pan, 360.0);
            head_.move_to(target_[0], target_[1], target_[2]);
            break;
          case pelco_d::kSetTilt:
            target_[1] = deg;
            head_.move_to(target_[0], target_[1], target_[2]);
            break;
          case pelco_d::kSetZoom:
            target_[2] = f->data();
            head_.move_to(target_[0], target_[1], target_[2]);
            break;
          case pelco_d::kQueryPan:
          case pelco_d::kQueryTilt:
          case pelco_d::kQueryZoom: {
            ++queries_;
            if (options_.drop_every_nth_query > 0 && queries_ % options_.drop_every_nth_query == 0)
              break;
            const PtzState now = state();
            if (f->command2 == pelco_d::kQueryPan)
              reply(pelco_d::kPanResponse, pelco_d::centidegrees(now.pan));
            else if (f->command2 == pelco_d::kQueryTilt)
              reply(pelco_d::kTiltResponse, pelco_d::centidegrees(now.tilt));
            else
              reply(pelco_d::kZoomResponse, static_cast<std::uint16_t>(std::lround(now.zoom)));
            break;
          }
          default:
            if ((f->command2 & 1) == 0) {  // a standard frame: the complete motion state
              const double pan_rate =
                  (f->data1 >= 0x40 ? 1.0 : f->data1 / 63.0) * options_.max_pan_speed;
              const double tilt_rate = f->data2 / 63.0 * options_.max_tilt_speed;
              const double p = (f->command2 & pelco_d::kPanRight)  ? pan_rate
                               : (f->command2 & pelco_d::kPanLeft) ? -pan_rate
                                                                   : 0;
              const double t = (f->command2 & pelco_d::kTiltDown) ? tilt_rate
                               : (f->command2 & pelco_d::kTiltUp) ? -tilt_rate
                                                                  : 0;
              const double z = (f->command2 & pelco_d::kZoomTele)   ? 5000
                               : (f->command2 & pelco_d::kZoomWide) ? -5000
                                                                    : 0;
              head_.set_velocity(p, t, z);
            }
        }
      } catch (const DeviceError&) {
        // The pty's other end went away mid-reply: keep serving for the next client.
      }
    }
  }
}

}  // namespace reach::surveillance
