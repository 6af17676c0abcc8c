#include "io/png_writer.hpp"

#include <fmt/format.h>
#include <png.h>
#include <zlib.h>

#include <cstdio>
#include <filesystem>

#include "core/error.hpp"

namespace fusionmap {

namespace {

struct PngFile {
  FILE* fp = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  ~PngFile() {
    if (png) png_destroy_write_struct(&png, info ? &info : nullptr);
    if (fp) std::fclose(fp);
  }
};

void encode(PngFile& f, const cv::Mat& img, PngCompression compression) {
  const int depth = img.depth() == CV_16U ? 16 : 8;
  const int colour = img.channels() == 3 ? PNG_COLOR_TYPE_RGB : PNG_COLOR_TYPE_GRAY;
  png_init_io(f.png, f.fp);
  png_set_IHDR(f.png, f.info, img.cols, img.rows, depth, colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  if (compression == PngCompression::kStored) {
    png_set_filter(f.png, 0, PNG_FILTER_NONE);
    png_set_compression_level(f.png, 0);
  } else {
    png_set_filter(f.png, 0, PNG_FILTER_SUB);
    png_set_compression_level(f.png, 1);
    png_set_compression_strategy(f.png, Z_HUFFMAN_ONLY);
  }
  png_write_info(f.png, f.info);
  if (depth == 16) png_set_swap(f.png);  // PNG is big-endian; the Mat is host (little-endian) order.
  if (colour == PNG_COLOR_TYPE_RGB) png_set_bgr(f.png);
  for (int r = 0; r < img.rows; ++r) png_write_row(f.png, const_cast<png_bytep>(img.ptr<png_byte>(r)));
  png_write_end(f.png, f.info);
}

}  // namespace

void write_png_fast(const std::string& path, const cv::Mat& img, PngCompression compression) {
  const bool supported = (img.type() == CV_8UC1 || img.type() == CV_8UC3 || img.type() == CV_16UC1) && img.isContinuous();
  if (!supported) throw Error(fmt::format("{}: only 8-bit grey / BGR and 16-bit grey images are written", path));
  const std::string tmp = path + ".tmp";
  {
    PngFile f;
    f.fp = std::fopen(tmp.c_str(), "wb");
    if (!f.fp) throw Error(fmt::format("{}: cannot open for writing", tmp));
    f.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    f.info = f.png ? png_create_info_struct(f.png) : nullptr;
    if (!f.png || !f.info) throw Error(fmt::format("{}: libpng could not start", path));
    if (setjmp(png_jmpbuf(f.png))) throw Error(fmt::format("{}: libpng failed while writing", path));
    encode(f, img, compression);
    if (std::fflush(f.fp) != 0) throw Error(fmt::format("{}: write failed (disk full?)", tmp));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(fmt::format("{}: cannot rename into place: {}", path, ec.message()));
}

}  // namespace fusionmap
