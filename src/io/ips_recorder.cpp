#include "io/ips_recorder.hpp"

#include <variant>

namespace fusionmap {

SerialPort::Reading CaptureRecorder::step(double timeout_s) {
  SerialPort::Reading r = port_.poll(timeout_s);
  CaptureRecord rec;
  rec.arrival_s = r.arrival_s;
  switch (r.event) {
    case SerialPort::Event::kNone: return r;
    case SerialPort::Event::kData:
      rec.kind = CaptureRecordKind::kData;
      rec.bytes = r.bytes;
      counts_.bytes += static_cast<long>(r.bytes.size());
      decoder_.feed(r.bytes.data(), r.bytes.size(), packets_);
      break;
    case SerialPort::Event::kConnected:
      rec.kind = CaptureRecordKind::kConnected;
      ++counts_.connects;
      break;
    case SerialPort::Event::kDisconnected:
      rec.kind = CaptureRecordKind::kDisconnected;
      ++counts_.disconnects;
      decoder_.finish(packets_);
      break;
  }
  if (rec.kind != CaptureRecordKind::kData) rec.bytes.assign(r.detail.begin(), r.detail.end());
  writer_.write(rec);
  for (const auto& p : packets_) counts_.positions += std::holds_alternative<marvelmind::HedgePosition>(p) ? 1 : 0;
  packets_.clear();
  return r;
}

}  // namespace fusionmap
