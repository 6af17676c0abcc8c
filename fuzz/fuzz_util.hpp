#pragma once
// Helpers for the libFuzzer targets: inputs that the readers take as files are written to a
// scratch file first, and every fusionmap::Error is an expected outcome of bad input. Anything
// else that escapes (another exception, a sanitizer report, a crash) is a finding.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace fusionmap::fuzz {

/// A per-process scratch file with this suffix (readers pick the format by the name).
inline std::string scratch(const std::string& suffix) {
  return (std::filesystem::temp_directory_path() / ("fusionmap_fuzz_" + std::to_string(::getpid()) + suffix)).string();
}

inline std::string write_scratch(const uint8_t* data, std::size_t size, const std::string& suffix) {
  const std::string path = scratch(suffix);
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                 static_cast<std::streamsize>(size));
  return path;
}

}  // namespace fusionmap::fuzz
