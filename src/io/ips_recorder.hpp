#pragma once
// Records a live Marvelmind serial port into a capture file: every event of the port (bytes,
// connect, disconnect) becomes one flushed capture record, and a live decoder keeps the counts
// that `fusionmap ips record` shows while it runs.
#include "io/ips_capture.hpp"
#include "io/serial_port.hpp"

namespace fusionmap {

struct RecorderCounts {
  long bytes = 0;        ///< Stream bytes recorded.
  long positions = 0;    ///< Position frames decoded live.
  long connects = 0;
  long disconnects = 0;
};

class CaptureRecorder {
 public:
  CaptureRecorder(SerialPort& port, CaptureWriter& writer) : port_(port), writer_(writer) {}
  /// Waits at most timeout_s for one port event, records it, and returns it.
  SerialPort::Reading step(double timeout_s);
  const RecorderCounts& counts() const { return counts_; }
  const marvelmind::DecoderStats& stream() const { return decoder_.stats(); }

 private:
  SerialPort& port_;
  CaptureWriter& writer_;
  marvelmind::StreamDecoder decoder_;
  std::vector<marvelmind::Packet> packets_;
  RecorderCounts counts_;
};

}  // namespace fusionmap
