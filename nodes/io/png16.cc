#include "io/png16.h"

#include <png.h>

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <stdexcept>

namespace graspflow::sources {

namespace {

// libpng reports errors by longjmp; the message is kept here, then thrown
// by C++ code once control is back outside libpng.
struct ErrorSink {
  char message[256] = {0};
};

void on_png_error(png_structp png, png_const_charp msg) {
  auto* sink = static_cast<ErrorSink*>(png_get_error_ptr(png));
  std::snprintf(sink->message, sizeof sink->message, "%s", msg);
  png_longjmp(png, 1);
}
void on_png_warning(png_structp, png_const_charp) {}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

// Reads into `out`; returns "" or an error. No C++ object is created after setjmp.
std::string read_impl(std::FILE* file, Gray16Image& out, std::vector<png_bytep>& rows) {
  ErrorSink sink;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &sink, on_png_error,
                                           on_png_warning);
  if (png == nullptr) return "cannot create PNG reader";
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return "cannot create PNG info";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return sink.message[0] ? sink.message : "corrupt PNG";
  }
  png_init_io(png, file);
  png_read_info(png, info);
  const png_uint_32 width = png_get_image_width(png, info);
  const png_uint_32 height = png_get_image_height(png, info);
  const int depth = png_get_bit_depth(png, info);
  const int colour = png_get_color_type(png, info);
  if (depth != 16 || colour != PNG_COLOR_TYPE_GRAY) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::snprintf(sink.message, sizeof sink.message,
                  "expected a 16-bit greyscale PNG, found %d-bit colour type %d", depth, colour);
    return sink.message;
  }
  if (width == 0 || height == 0 || width > 16384 || height > 16384) {
    png_destroy_read_struct(&png, &info, nullptr);
    return "implausible image size";
  }
  png_set_swap(png);  // PNG stores 16-bit samples big-endian; we want host order
  out.width = static_cast<int>(width);
  out.height = static_cast<int>(height);
  if (rows.size() != height) {
    png_destroy_read_struct(&png, &info, nullptr);
    return "internal: row buffer size";
  }
  for (png_uint_32 y = 0; y < height; ++y)
    rows[y] = reinterpret_cast<png_bytep>(out.pixels.data() + static_cast<std::size_t>(y) * width);
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return "";
}

// Peeks at the IHDR to size the buffers before the setjmp-guarded read:
// the size, and the bytes of its raw (filtered, uncompressed) image data.
bool peek_size(std::FILE* file, png_uint_32& width, png_uint_32& height, double& raw_bytes) {
  unsigned char header[26] = {};
  const std::size_t got = std::fread(header, 1, sizeof header, file);
  if (got < 24) return false;  // the size is all a reader needs to be told it is too short
  std::rewind(file);
  if (png_sig_cmp(header, 0, 8) != 0) return false;
  width = (png_uint_32(header[16]) << 24) | (png_uint_32(header[17]) << 16) |
          (png_uint_32(header[18]) << 8) | png_uint_32(header[19]);
  height = (png_uint_32(header[20]) << 24) | (png_uint_32(header[21]) << 16) |
           (png_uint_32(header[22]) << 8) | png_uint_32(header[23]);
  const int bit_depth = std::max<int>(1, header[24]);
  const int channels = header[25] == 2 ? 3 : header[25] == 4 ? 2 : header[25] == 6 ? 4 : 1;
  raw_bytes = static_cast<double>(height) *
              (1.0 + std::ceil(static_cast<double>(width) * channels * bit_depth / 8.0));
  return true;
}

// Deflate cannot inflate more than 1032 bytes from one (258-byte matches in
// 2-bit codes): a file smaller than its image data over that cannot hold it.
constexpr double kMaxDeflateRatio = 1032.0;

}  // namespace

Gray16Image read_png16(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw std::runtime_error(path + ": is a folder, not a PNG file");
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  png_uint_32 width = 0, height = 0;
  double raw_bytes = 0;
  if (!peek_size(file.get(), width, height, raw_bytes))
    throw std::runtime_error(path + ": not a PNG file (bad signature or too short)");
  if (width == 0 || height == 0 || width > 16384 || height > 16384)
    throw std::runtime_error(path + ": implausible PNG size " + std::to_string(width) + "x" +
                             std::to_string(height));
  // Before the buffers are made: a few bytes claiming 16384 x 16384 would
  // otherwise take 512 MB and seconds to fill.
  const auto file_bytes = std::filesystem::file_size(path, ec);
  if (!ec && static_cast<double>(file_bytes) * kMaxDeflateRatio < raw_bytes)
    throw std::runtime_error(path + ": truncated PNG: " + std::to_string(file_bytes) + " bytes cannot hold " +
                             std::to_string(width) + "x" + std::to_string(height) + " pixels");
  Gray16Image image;
  image.pixels.resize(static_cast<std::size_t>(width) * height);
  std::vector<png_bytep> rows(height);
  const std::string error = read_impl(file.get(), image, rows);
  if (!error.empty()) {
    // libpng says "Read Error" when the data ends early.
    if (std::feof(file.get()) != 0)
      throw std::runtime_error(path + ": truncated PNG: the file ends before its image data (" +
                               error + ")");
    throw std::runtime_error(path + ": corrupt PNG: " + error);
  }
  return image;
}

namespace {
void append_to_string(png_structp png, png_bytep data, png_size_t size) {
  static_cast<std::string*>(png_get_io_ptr(png))->append(reinterpret_cast<const char*>(data), size);
}
void flush_nothing(png_structp) {}

// Into `file`, or with file null into `memory`.
std::string write_impl(std::FILE* file, int width, int height, int bit_depth, int colour,
                       bool swap, std::vector<png_bytep>& rows, std::string* memory = nullptr,
                       int level = 3) {
  ErrorSink sink;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, on_png_error,
                                            on_png_warning);
  if (png == nullptr) return "cannot create PNG writer";
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return "cannot create PNG info";
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return sink.message[0] ? sink.message : "PNG write failed";
  }
  if (file != nullptr) png_init_io(png, file);
  else png_set_write_fn(png, memory, append_to_string, flush_nothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
               bit_depth, colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, level);
  png_write_info(png, info);
  if (swap) png_set_swap(png);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return "";
}
}  // namespace

void write_png16(const std::string& path, const Gray16Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height)
    throw std::invalid_argument(path + ": image size does not match its pixels");
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y)
    rows[y] = reinterpret_cast<png_bytep>(
        const_cast<std::uint16_t*>(image.pixels.data()) + static_cast<std::size_t>(y) * image.width);
  const std::string error =
      write_impl(file.get(), image.width, image.height, 16, PNG_COLOR_TYPE_GRAY, true, rows);
  if (!error.empty()) throw std::runtime_error(path + ": " + error);
  if (std::fflush(file.get()) != 0) throw std::runtime_error(path + ": write failed");
}

namespace {
// The rows of an 8-bit RGB image for libpng; `what` names it in the error.
std::vector<png_bytep> rgb_rows(const std::string& what, int width, int height, const std::vector<std::uint8_t>& rgb) {
  if (width <= 0 || height <= 0 || rgb.size() != static_cast<std::size_t>(width) * height * 3)
    throw std::invalid_argument(what + ": image size does not match its pixels");
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y)
    rows[y] = const_cast<png_bytep>(rgb.data() + static_cast<std::size_t>(y) * width * 3);
  return rows;
}
}  // namespace

void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb) {
  std::vector<png_bytep> rows = rgb_rows(path, width, height, rgb);
  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "wb"));
  if (!file) throw std::runtime_error(path + ": cannot create: " + std::strerror(errno));
  const std::string error = write_impl(file.get(), width, height, 8, PNG_COLOR_TYPE_RGB, false, rows);
  if (!error.empty()) throw std::runtime_error(path + ": " + error);
  if (std::fflush(file.get()) != 0) throw std::runtime_error(path + ": write failed");
}

std::string encode_png_rgb(int width, int height, const std::vector<std::uint8_t>& rgb, int level) {
  std::vector<png_bytep> rows = rgb_rows("PNG", width, height, rgb);
  std::string out;
  const std::string error =
      write_impl(nullptr, width, height, 8, PNG_COLOR_TYPE_RGB, false, rows, &out, std::clamp(level, 0, 9));
  if (!error.empty()) throw std::runtime_error("PNG: " + error);
  return out;
}

}  // namespace graspflow::sources
