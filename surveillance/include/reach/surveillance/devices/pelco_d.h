// SPDX-License-Identifier: Apache-2.0
// The Pelco-D protocol (Pelco TF-0002, "Pelco D Protocol Manual", v2 rev. 1, 2003): 7-byte
// frames over RS-485, 8N1.
//
//   FF  address  command1  command2  data1  data2  checksum
//   checksum = (address + command1 + command2 + data1 + data2) mod 256   (sync byte excluded)
//
// A standard frame is a complete motion state (bits of command2: 0x02 pan right, 0x04 pan left,
// 0x08 tilt up, 0x10 tilt down, 0x20 zoom tele, 0x40 zoom wide; data1 pan speed 0..0x3F, 0x40
// turbo; data2 tilt speed 0..0x3F). Extended commands have command2 odd: 0x4B/0x4D/0x4F set
// pan/tilt/zoom position (data = MSB, LSB; pan and tilt in hundredths of a degree, 0..35999),
// 0x51/0x53/0x55 query them, and the device answers 0x59/0x5B/0x5D with the same frame layout.
// docs/hardware.md has the whole table; tests/devices/test_pelco_d.cpp checks every published
// vector.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace reach::surveillance::pelco_d {

struct Frame {
  std::uint8_t address = 1, command1 = 0, command2 = 0, data1 = 0, data2 = 0;
  std::uint8_t checksum = 0;  ///< as received (encode() computes it)
  std::uint16_t data() const { return static_cast<std::uint16_t>(data1 << 8 | data2); }
  bool operator==(const Frame&) const = default;
};

using Bytes = std::array<std::uint8_t, 7>;

std::uint8_t checksum(const Frame& f);
/// The frame's 7 bytes with its checksum computed.
Bytes encode(Frame f);
/// Decodes 7 bytes; nullopt unless byte 0 is 0xFF. `checksum_valid` tells whether it matched.
struct Decoded {
  Frame frame;
  bool checksum_valid = false;
};
std::optional<Decoded> decode(std::span<const std::uint8_t> bytes);

// Standard motion (speeds 0..0x3F; pan speed 0x40 = turbo).
enum Direction : std::uint8_t {
  kPanRight = 0x02,
  kPanLeft = 0x04,
  kTiltUp = 0x08,
  kTiltDown = 0x10,
  kZoomTele = 0x20,
  kZoomWide = 0x40
};
Frame motion(std::uint8_t address, std::uint8_t directions, std::uint8_t pan_speed,
             std::uint8_t tilt_speed);
Frame stop(std::uint8_t address);

// Extended commands.
enum Opcode : std::uint8_t {
  kSetPreset = 0x03,
  kClearPreset = 0x05,
  kGoToPreset = 0x07,
  kSetPan = 0x4B,
  kSetTilt = 0x4D,
  kSetZoom = 0x4F,
  kQueryPan = 0x51,
  kQueryTilt = 0x53,
  kQueryZoom = 0x55,
  kPanResponse = 0x59,
  kTiltResponse = 0x5B,
  kZoomResponse = 0x5D
};
Frame extended(std::uint8_t address, std::uint8_t opcode, std::uint16_t data);
/// Hundredths of a degree, reduced modulo 36000 (pan wraps; tilt above the horizon is 36000 - t).
std::uint16_t centidegrees(double degrees);
/// The inverse: 0..35999 hundredths to degrees in [-180, 180).
double degrees_from(std::uint16_t centidegrees);

/// The frame's command, by name: "stop", "pan-left", "pan-right+tilt-up", "set-pan",
/// "query-tilt", "pan-response", "go-to-preset", "extended-0x..", ...
std::string command_name(const Frame& f);
/// What is suspicious about a frame whose checksum is valid: a motion frame whose speed byte is
/// on the other axis (the published "tilt down medium" FF 01 00 10 20 00 31 has its speed in the
/// pan byte), speeds out of range, command2 bit 0 on an unknown opcode. Empty if none.
std::vector<std::string> lint(const Frame& f);
/// Hex bytes separated by spaces, upper case: "FF 01 00 08 00 3F 48".
std::string to_hex(std::span<const std::uint8_t> bytes);
/// Parses hex bytes ("FF 01 00", "ff0100", "0xFF,0x01"); throws std::invalid_argument.
std::vector<std::uint8_t> parse_hex(const std::string& text);

/// Reassembles frames from a byte stream: skips bytes until a 0xFF that starts a frame whose
/// checksum is valid, so garbage, split reads and interleaved foreign bytes are tolerated. A
/// candidate with a bad checksum costs one byte (counted in `discarded()`), not a whole frame,
/// since a 0xFF data byte can look like a sync byte.
class StreamParser {
 public:
  void feed(std::span<const std::uint8_t> bytes);
  /// The next complete, valid frame, if any.
  std::optional<Frame> next();
  std::size_t discarded() const { return discarded_; }

 private:
  std::deque<std::uint8_t> buffer_;
  std::size_t discarded_ = 0;
};

}  // namespace reach::surveillance::pelco_d
