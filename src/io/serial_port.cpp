#include "io/serial_port.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "core/error.hpp"

namespace fusionmap {

namespace {

speed_t speed_of(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 500000: return B500000;
    case 921600: return B921600;
    default: return B0;
  }
}

std::string errno_text(const char* call) { return std::string(call) + ": " + std::strerror(errno); }

/// Raw 8N1, no flow control, reads that return at once (VMIN = VTIME = 0).
bool configure(int fd, int baud, std::string& why) {
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) {
    why = errno_text("tcgetattr");
    return false;
  }
  cfmakeraw(&tio);
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (cfsetispeed(&tio, speed_of(baud)) != 0 || cfsetospeed(&tio, speed_of(baud)) != 0 || tcsetattr(fd, TCSANOW, &tio) != 0) {
    why = errno_text("tcsetattr");
    return false;
  }
  return true;
}

int to_ms(double s) { return static_cast<int>(std::clamp(std::ceil(s * 1e3), 0.0, 3.6e6)); }

}  // namespace

void validate(const SerialOptions& opt) {
  if (speed_of(opt.baud) == B0) {
    throw Error("serial option 'baud': " + std::to_string(opt.baud) +
                " is not one of 9600, 19200, 38400, 57600, 115200, 230400, 460800, 500000, 921600");
  }
  if (!(opt.reconnect_interval_s > 0.0) || !std::isfinite(opt.reconnect_interval_s)) {
    throw Error("serial option 'reconnect_interval_s': must be a positive number of seconds");
  }
}

double host_time_s() {
  using namespace std::chrono;
  static const double system0 = duration<double>(system_clock::now().time_since_epoch()).count();
  static const steady_clock::time_point steady0 = steady_clock::now();
  return system0 + duration<double>(steady_clock::now() - steady0).count();
}

SerialPort::SerialPort(std::string path, SerialOptions opt, Clock clock)
    : path_(std::move(path)), opt_(opt), clock_(std::move(clock)) {
  validate(opt_);
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) ::close(fd_);
}

SerialPort::Reading SerialPort::try_connect(double timeout_s) {
  Reading r;
  const double now = clock_();
  if (now < next_attempt_s_) {
    std::this_thread::sleep_for(std::chrono::duration<double>(std::min(timeout_s, next_attempt_s_ - now)));
    r.arrival_s = clock_();
    r.detail = last_error_;
    return r;
  }
  next_attempt_s_ = now + opt_.reconnect_interval_s;
  const int fd = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    last_error_ = path_ + ": " + errno_text("open");
    r.arrival_s = clock_();
    r.detail = last_error_;
    return r;
  }
  if (!isatty(fd)) {
    ::close(fd);
    throw Error(path_ + ": not a serial device (a terminal device is needed)");
  }
  std::string why;
  if (!configure(fd, opt_.baud, why)) {
    ::close(fd);
    last_error_ = path_ + ": " + why;
    r.arrival_s = clock_();
    r.detail = last_error_;
    return r;
  }
  fd_ = fd;
  r.event = Event::kConnected;
  r.arrival_s = clock_();
  r.detail = path_;
  return r;
}

SerialPort::Reading SerialPort::disconnect(const std::string& why) {
  ::close(fd_);
  fd_ = -1;
  // Try again at once: a device that re-enumerates quickly should lose as little as possible.
  next_attempt_s_ = -1e300;
  last_error_ = path_ + ": " + why;
  Reading r;
  r.event = Event::kDisconnected;
  r.arrival_s = clock_();
  r.detail = why;
  return r;
}

SerialPort::Reading SerialPort::poll(double timeout_s) {
  if (fd_ < 0) return try_connect(timeout_s);
  pollfd p{fd_, POLLIN, 0};
  const int ready = ::poll(&p, 1, to_ms(timeout_s));
  Reading r;
  if (ready < 0) {
    if (errno == EINTR) {
      r.arrival_s = clock_();
      return r;
    }
    return disconnect(errno_text("poll"));
  }
  if (ready == 0) {
    r.arrival_s = clock_();
    return r;
  }
  if (p.revents & POLLIN) {
    uint8_t buf[4096];
    const ssize_t n = ::read(fd_, buf, sizeof buf);
    if (n > 0) {
      r.event = Event::kData;
      r.arrival_s = clock_();
      r.bytes.assign(buf, buf + n);
      return r;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      r.arrival_s = clock_();
      return r;
    }
    return disconnect(n == 0 ? "end of stream (device closed)" : errno_text("read"));
  }
  if (p.revents & (POLLHUP | POLLERR | POLLNVAL)) return disconnect("the device hung up");
  r.arrival_s = clock_();
  return r;
}

}  // namespace fusionmap
