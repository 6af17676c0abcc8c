#pragma once
// Fast PNG writing for image streams: libpng with the Sub filter and Huffman-only deflate. On noisy
// sensor images this is about twice as fast as OpenCV's imwrite (which tries every filter) for
// files within 10 % of the size. Lossless, readable by any PNG decoder.
#include <opencv2/core.hpp>
#include <string>

namespace fusionmap {

/// How the image data is deflated: Huffman-only (the default: noisy sensor images compress
/// little more with LZ77), or stored uncompressed, for scratch files that are read back once
/// (several times faster to write and to read, about 1.5x the size).
enum class PngCompression { kHuffman, kStored };

/// Writes CV_8UC1, CV_8UC3 (BGR) or CV_16UC1. Throws Error naming the file on failure; the
/// file appears complete or not at all (written to a temporary name, then renamed).
void write_png_fast(const std::string& path, const cv::Mat& image, PngCompression compression = PngCompression::kHuffman);

}  // namespace fusionmap
