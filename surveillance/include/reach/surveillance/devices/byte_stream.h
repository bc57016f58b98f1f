// SPDX-License-Identifier: Apache-2.0
// Byte streams for serial protocols: a serial port (termios, raw 8N1), a pseudo-terminal, or a
// TCP serial server (a "serial device server" that bridges RS-485 to a socket).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include "reach/surveillance/devices/device_error.h"

namespace reach::surveillance {

class ByteStream {
 public:
  ByteStream() = default;
  ByteStream(const ByteStream&) = delete;
  ByteStream& operator=(const ByteStream&) = delete;
  virtual ~ByteStream() = default;
  /// Writes every byte or throws DeviceError.
  virtual void write(std::span<const std::uint8_t> bytes) = 0;
  /// Reads what is available, waiting up to `timeout`; 0 bytes on timeout. Throws DeviceError
  /// when the peer has gone (end of file, hang-up) or on an I/O error.
  virtual std::size_t read(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) = 0;
  virtual std::string name() const = 0;
};

/// A stream over a file descriptor it owns (closed on destruction).
class FdStream final : public ByteStream {
 public:
  FdStream(int fd, std::string name) : fd_(fd), name_(std::move(name)) {}
  ~FdStream() override;
  void write(std::span<const std::uint8_t> bytes) override;
  std::size_t read(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) override;
  std::string name() const override { return name_; }
  int fd() const { return fd_; }

 private:
  int fd_;
  std::string name_;
};

/// Opens a serial port or pty in raw mode, 8N1, no flow control, at `baud` (one of the standard
/// rates 1200..230400; a pty ignores it). Throws DeviceError naming the path.
std::unique_ptr<FdStream> open_serial(const std::string& path, int baud = 2400);
/// Connects to host:port (TCP_NODELAY). Throws DeviceError.
std::unique_ptr<FdStream> open_tcp(const std::string& host, int port,
                                   std::chrono::milliseconds timeout = std::chrono::seconds(3));

/// A pseudo-terminal pair: the master end (for a simulator) and the slave's path (for a client).
struct Pty {
  std::unique_ptr<FdStream> master;
  std::string slave_path;
};
Pty open_pty();

}  // namespace reach::surveillance
