// SPDX-License-Identifier: Apache-2.0
#include "reach/surveillance/devices/byte_stream.h"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "reach/core/error.h"
#include "reach/surveillance/devices/device_error.h"

namespace reach::surveillance {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& name) {
  throw DeviceError(name + ": " + what + ": " + std::strerror(errno));
}

speed_t baud_constant(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      throw DeviceError("unsupported baud rate " + std::to_string(baud) +
                        " (1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200 or 230400)");
  }
}

void make_raw(int fd, int baud, const std::string& name) {
  termios t{};
  if (tcgetattr(fd, &t) != 0) fail("not a terminal (tcgetattr)", name);
  cfmakeraw(&t);  // 8 data bits, no parity, no echo, no line editing
  t.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS | PARENB);
  t.c_cflag |= CLOCAL | CREAD | CS8;
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  const speed_t s = baud_constant(baud);
  cfsetispeed(&t, s);
  cfsetospeed(&t, s);
  if (tcsetattr(fd, TCSANOW, &t) != 0) fail("cannot configure the port (tcsetattr)", name);
}

}  // namespace

FdStream::~FdStream() {
  if (fd_ >= 0) ::close(fd_);
}

void FdStream::write(std::span<const std::uint8_t> bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
    if (n < 0 && errno == ENOTSOCK) {
      const ssize_t m = ::write(fd_, bytes.data() + done, bytes.size() - done);
      if (m < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (m < 0) fail("write failed", name_);
      done += static_cast<std::size_t>(m);
      continue;
    }
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n < 0) fail("write failed (connection lost?)", name_);
    done += static_cast<std::size_t>(n);
  }
}

std::size_t FdStream::read(std::span<std::uint8_t> buffer, std::chrono::milliseconds timeout) {
  pollfd p{fd_, POLLIN, 0};
  int r;
  do {
    r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  } while (r < 0 && errno == EINTR);
  if (r < 0) fail("poll failed", name_);
  if (r == 0) return 0;
  if ((p.revents & POLLIN) == 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)))
    throw DeviceError(name_ + ": the connection was closed by the other end");
  const ssize_t n = ::read(fd_, buffer.data(), buffer.size());
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  if (n < 0 && errno == EIO) throw DeviceError(name_ + ": the other end hung up");
  if (n < 0) fail("read failed", name_);
  if (n == 0) throw DeviceError(name_ + ": the connection was closed by the other end");
  return static_cast<std::size_t>(n);
}

std::unique_ptr<FdStream> open_serial(const std::string& path, int baud) {
  const speed_t check = baud_constant(baud);
  (void)check;
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) fail("cannot open the serial port", path);
  auto s = std::make_unique<FdStream>(fd, path);
  make_raw(fd, baud, path);
  return s;
}

std::unique_ptr<FdStream> open_tcp(const std::string& host, int port,
                                   std::chrono::milliseconds timeout) {
  const std::string name = host + ":" + std::to_string(port);
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (const int e = getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res); e != 0)
    throw DeviceError(name + ": cannot resolve the host: " + gai_strerror(e));
  std::string last = "no address";
  for (addrinfo* a = res; a != nullptr; a = a->ai_next) {
    const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd < 0) continue;
    int r = ::connect(fd, a->ai_addr, a->ai_addrlen);
    if (r < 0 && errno == EINPROGRESS) {
      pollfd p{fd, POLLOUT, 0};
      r = ::poll(&p, 1, static_cast<int>(timeout.count()));
      int err = 0;
      socklen_t len = sizeof err;
      if (r == 1 && getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0) {
        r = 0;
      } else {
        errno = r == 0 ? ETIMEDOUT : err;
        r = -1;
      }
    }
    if (r == 0) {
      freeaddrinfo(res);
      const int one = 1;
      setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
      return std::make_unique<FdStream>(fd, name);
    }
    last = std::strerror(errno);
    ::close(fd);
  }
  freeaddrinfo(res);
  throw DeviceError(name + ": cannot connect: " + last);
}

Pty open_pty() {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
  if (master < 0) fail("cannot open a pseudo-terminal", "/dev/ptmx");
  auto stream = std::make_unique<FdStream>(master, "pty master");
  if (grantpt(master) != 0 || unlockpt(master) != 0) fail("cannot unlock the pty", "/dev/ptmx");
  char path[128];
  if (ptsname_r(master, path, sizeof path) != 0) fail("ptsname", "/dev/ptmx");
  make_raw(master, 9600, "pty master");
  return {std::move(stream), path};
}

}  // namespace reach::surveillance
