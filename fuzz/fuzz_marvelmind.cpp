// libFuzzer target: the Marvelmind stream decoder fed in chunks whose sizes the input picks, and
// the capture parser with its decoder. Checks the decoder's own invariants as it goes.
#include <cstdlib>
#include <vector>

#include "core/error.hpp"
#include "io/ips_capture.hpp"
#include "io/marvelmind.hpp"

using namespace fusionmap;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::vector<uint8_t> bytes(data + 1, data + size);
  if (data[0] & 1) {
    try {
      const Capture c = parse_capture(bytes, "fuzz.bin");
      const IpsDecodeResult r = decode_capture(c);
      (void)format_decode_summary(r);
    } catch (const Error&) {
    }
    return 0;
  }
  marvelmind::StreamDecoder d;
  std::vector<marvelmind::Packet> out;
  const std::size_t chunk = 1 + (data[0] >> 1);  // 1..128 bytes per feed.
  long fed = 0;
  for (std::size_t at = 0; at < bytes.size(); at += chunk) {
    const std::size_t n = std::min(chunk, bytes.size() - at);
    d.feed(bytes.data() + at, n, out);
    fed += static_cast<long>(n);
    if (d.pending() > 262 + chunk) std::abort();  // Never holds more than one frame's worth.
  }
  d.finish(out);
  const marvelmind::DecoderStats& s = d.stats();
  if (d.pending() != 0 || static_cast<long>(out.size()) != s.frames || s.bytes_skipped > fed) std::abort();
  for (const auto& p : out) {
    if (const auto* h = std::get_if<marvelmind::HedgePosition>(&p)) (void)marvelmind::encode(*h);
  }
  return 0;
}
