// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/devices/pelco_d.h"
#include "reach/surveillance/devices/device_error.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace reach::surveillance::pelco_d {

std::uint8_t checksum(const Frame& f) {
  return static_cast<std::uint8_t>((f.address + f.command1 + f.command2 + f.data1 + f.data2) &
                                   0xFF);
}

Bytes encode(Frame f) {
  return {0xFF, f.address, f.command1, f.command2, f.data1, f.data2, checksum(f)};
}

std::optional<Decoded> decode(std::span<const std::uint8_t> b) {
  if (b.size() != 7 || b[0] != 0xFF) return std::nullopt;
  Decoded d;
  d.frame = {b[1], b[2], b[3], b[4], b[5], b[6]};
  d.checksum_valid = checksum(d.frame) == b[6];
  return d;
}

Frame motion(std::uint8_t address, std::uint8_t directions, std::uint8_t pan_speed,
             std::uint8_t tilt_speed) {
  // Bit 0 of command2 marks extended commands: never set it on a motion frame.
  Frame f{address,
          0,
          static_cast<std::uint8_t>(directions & 0x7E),
          static_cast<std::uint8_t>(pan_speed > 0x40 ? 0x40 : pan_speed),
          static_cast<std::uint8_t>(tilt_speed > 0x3F ? 0x3F : tilt_speed),
          0};
  f.checksum = checksum(f);
  return f;
}

Frame stop(std::uint8_t address) {
  return motion(address, 0, 0, 0);
}

Frame extended(std::uint8_t address, std::uint8_t opcode, std::uint16_t data) {
  Frame f{address,
          0,
          opcode,
          static_cast<std::uint8_t>(data >> 8),
          static_cast<std::uint8_t>(data & 0xFF),
          0};
  f.checksum = checksum(f);
  return f;
}

std::uint16_t centidegrees(double degrees) {
  // A full turn either way: anything else (NaN, 1e17) is a mistake, and lround would turn it
  // into an arbitrary angle.
  if (!(degrees >= -360.0 && degrees <= 360.0))
    throw DeviceError("Pelco-D: refused the angle " + std::to_string(degrees) +
                      " degrees (an angle on the wire must be in [-360, 360])");
  long c = std::lround(degrees * 100.0) % 36000;
  if (c < 0) c += 36000;
  return static_cast<std::uint16_t>(c);
}

double degrees_from(std::uint16_t c) {
  const double d = static_cast<double>(c % 36000) / 100.0;
  return d >= 180.0 ? d - 360.0 : d;
}

std::string command_name(const Frame& f) {
  if (f.command2 & 1) {
    switch (f.command2) {
      case kSetPreset:
        return "set-preset";
      case kClearPreset:
        return "clear-preset";
      case kGoToPreset:
        return "go-to-preset";
      case 0x09:
        return "set-aux";
      case 0x0B:
        return "clear-aux";
      case 0x0F:
        return "remote-reset";
      case 0x15:
        return "write-char";
      case 0x17:
        return "clear-screen";
      case 0x25:
        return "zoom-speed";
      case 0x27:
        return "focus-speed";
      case kSetPan:
        return "set-pan";
      case kSetTilt:
        return "set-tilt";
      case kSetZoom:
        return "set-zoom";
      case kQueryPan:
        return "query-pan";
      case kQueryTilt:
        return "query-tilt";
      case kQueryZoom:
        return "query-zoom";
      case kPanResponse:
        return "pan-response";
      case kTiltResponse:
        return "tilt-response";
      case kZoomResponse:
        return "zoom-response";
      default: {
        char buf[24];
        std::snprintf(buf, sizeof buf, "extended-0x%02X", f.command2);
        return buf;
      }
    }
  }
  std::string name;
  auto add = [&](const char* part) { name += (name.empty() ? "" : "+") + std::string(part); };
  if (f.command1 & 0x08) add(f.command1 & 0x80 ? "camera-on" : "camera-off");
  if (f.command1 & 0x10) add(f.command1 & 0x80 ? "auto-scan" : "manual-scan");
  if (f.command1 & 0x04) add("iris-close");
  if (f.command1 & 0x02) add("iris-open");
  if (f.command1 & 0x01) add("focus-near");
  if (f.command2 & 0x80) add("focus-far");
  if (f.command2 & kZoomWide) add("zoom-out");
  if (f.command2 & kZoomTele) add("zoom-in");
  if (f.command2 & kTiltDown) add("tilt-down");
  if (f.command2 & kTiltUp) add("tilt-up");
  if (f.command2 & kPanLeft) add("pan-left");
  if (f.command2 & kPanRight) add("pan-right");
  return name.empty() ? "stop" : name;
}

std::vector<std::string> lint(const Frame& f) {
  std::vector<std::string> w;
  if (f.command2 & 1) {
    if (command_name(f).rfind("extended-", 0) == 0) w.push_back("unknown extended opcode");
    return w;
  }
  const bool pan = f.command2 & (kPanLeft | kPanRight), tilt = f.command2 & (kTiltUp | kTiltDown);
  if ((f.command2 & kPanLeft) && (f.command2 & kPanRight)) w.push_back("pan left and right");
  if ((f.command2 & kTiltUp) && (f.command2 & kTiltDown)) w.push_back("tilt up and down");
  if (pan && f.data1 == 0) w.push_back("pan without pan speed (data1 = 0)");
  if (tilt && f.data2 == 0) w.push_back("tilt without tilt speed (data2 = 0)");
  if (!pan && f.data1 != 0) w.push_back("pan speed (data1) set without a pan direction");
  if (!tilt && f.data2 != 0) w.push_back("tilt speed (data2) set without a tilt direction");
  if (f.data1 > 0x40) w.push_back("pan speed above 0x40 (turbo)");
  if (f.data2 > 0x3F) w.push_back("tilt speed above 0x3F");
  return w;
}

std::string to_hex(std::span<const std::uint8_t> bytes) {
  std::string s;
  char buf[4];
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%02X", bytes[i]);
    if (i) s += ' ';
    s += buf;
  }
  return s;
}

std::vector<std::uint8_t> parse_hex(const std::string& text) {
  std::vector<std::uint8_t> out;
  std::string digits;
  auto flush = [&] {
    if (digits.empty()) return;
    if (digits.size() % 2)
      throw std::invalid_argument("odd number of hex digits in '" + digits + "'");
    for (std::size_t i = 0; i < digits.size(); i += 2)
      out.push_back(static_cast<std::uint8_t>(std::stoi(digits.substr(i, 2), nullptr, 16)));
    digits.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '0' && i + 1 < text.size() && (text[i + 1] == 'x' || text[i + 1] == 'X') &&
        digits.empty()) {
      ++i;
      continue;
    }
    if (std::isxdigit(static_cast<unsigned char>(c))) {
      digits += c;
    } else if (c == ' ' || c == ',' || c == ':' || c == '\t' || c == '\n') {
      flush();
    } else {
      throw std::invalid_argument(std::string("not a hex digit: '") + c + "'");
    }
  }
  flush();
  return out;
}

void StreamParser::feed(std::span<const std::uint8_t> bytes) {
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

std::optional<Frame> StreamParser::next() {
  while (!buffer_.empty()) {
    if (buffer_.front() != 0xFF) {
      buffer_.pop_front();
      ++discarded_;
      continue;
    }
    if (buffer_.size() < 7) return std::nullopt;  // wait for the rest of the frame
    const Frame f{buffer_[1], buffer_[2], buffer_[3], buffer_[4], buffer_[5], buffer_[6]};
    if (checksum(f) == f.checksum) {
      buffer_.erase(buffer_.begin(), buffer_.begin() + 7);
      return f;
    }
    buffer_.pop_front();  // a false sync byte: resynchronise one byte later
    ++discarded_;
  }
  return std::nullopt;
}

}  // namespace reach::surveillance::pelco_d
