#pragma once
// PLY files of coloured clouds: binary little-endian, x y z float and red green blue uchar, as
// CloudCompare, MeshLab and Open3D read them.
#include <string>

#include "mapping/point_cloud.hpp"

namespace fusionmap::mapping {

/// Writes atomically (a temporary file renamed over `path`); an Error names the file on failure.
void write_ply(const std::string& path, const Cloud& cloud);

/// Reads what write_ply writes (for tests and tools); an Error names the file and why otherwise.
Cloud read_ply(const std::string& path);

}  // namespace fusionmap::mapping
