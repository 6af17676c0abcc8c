#pragma once
// A serial device read the way a Marvelmind hedgehog needs (SENSORS.md: USB CDC or UART, 8N1):
// raw mode, 8 data bits, no parity, one stop bit, no flow control, non-blocking. The port opens
// the device when it appears, stamps every chunk of bytes with the host time it arrived, and when
// the device is unplugged (a read error or a hang-up) closes it and opens the same path again
// once it is back. poll() is the only call: it waits at most the given time and reports one event.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace fusionmap {

struct SerialOptions {
  /// Line rate in baud for a UART (USB CDC ignores it). One of 9600, 19200, 38400, 57600, 115200,
  /// 230400, 460800, 500000, 921600.
  int baud = 115200;
  /// How often a device that is absent is tried again, s.
  double reconnect_interval_s = 0.5;
};

/// Checks the options; throws ConfigError naming the key.
void validate(const SerialOptions& opt);

/// Host time in seconds since the Unix epoch that never goes backwards: the system clock read once,
/// then advanced by the steady clock (a clock step during a recording cannot reorder its stamps).
double host_time_s();

class SerialPort {
 public:
  using Clock = std::function<double()>;
  enum class Event {
    kNone,          ///< Nothing happened within the timeout (detail: why the device is absent, if it is).
    kData,          ///< Bytes arrived.
    kConnected,     ///< The device was opened (detail: its path).
    kDisconnected,  ///< The device went away (detail: the reason).
  };
  struct Reading {
    Event event = Event::kNone;
    double arrival_s = 0.0;       ///< Host time of the event (for data: right after the read returned).
    std::vector<uint8_t> bytes;   ///< kData only.
    std::string detail;
  };

  /// Does not open the device yet: the first poll() does. A path that exists but is not a
  /// terminal device is an Error then.
  explicit SerialPort(std::string path, SerialOptions opt = {}, Clock clock = host_time_s);
  ~SerialPort();
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  /// Waits at most timeout_s for one event and returns it.
  Reading poll(double timeout_s);
  bool connected() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

 private:
  Reading try_connect(double timeout_s);
  Reading disconnect(const std::string& why);
  std::string path_;
  SerialOptions opt_;
  Clock clock_;
  int fd_ = -1;
  double next_attempt_s_ = -1e300;
  std::string last_error_;
};

}  // namespace fusionmap
