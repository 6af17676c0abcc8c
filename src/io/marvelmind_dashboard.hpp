#pragma once
// The Marvelmind dashboard's CSV log (the hedgehog log it writes beside itself), read into the
// dataset's IPS rows. Two line layouts are read, told apart by their field count:
//   positions with raw distances (the vendor's operation manual, "CSV format"):
//     unix_ms, ms since the previous record, ms since the dashboard started, hedge address,
//     x_m, y_m, z_m, then (beacon address, distance_m) once per stationary beacon
//     -> an odd field count of at least 7;
//   record type 41,17 (SENSORS.md): the same three time fields, 41, 17, then hedge address,
//     x_m, y_m, z_m, flags, angle, timeshift_ms -> 12 fields.
// Any other even field count is a record type not read here: counted and skipped. Fixes are
// stamped with the Unix time (t = unix_ms / 1000); the first layout has no flags (0 = valid) and
// no latency field (0). A field that is not a number, or a Unix time that goes backwards, is a
// ParseError naming the file, line and field.
#include <string>

#include "io/ips_capture.hpp"

namespace fusionmap {

IpsDecodeResult read_dashboard_log(const std::string& path, const IpsDecodeOptions& opt = {});

}  // namespace fusionmap
