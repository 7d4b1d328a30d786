// 16-bit greyscale PNG read/write with libpng (PCL's PNG helpers are not
// built on Debian 12). Errors throw std::runtime_error naming the file.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace graspflow::sources {

struct Gray16Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint16_t> pixels;  ///< row-major
};

/// Reads a 16-bit greyscale PNG. Rejects other bit depths and colour types,
/// truncated or corrupt files, with a message naming the file.
Gray16Image read_png16(const std::string& path);

/// Writes a 16-bit greyscale PNG (creates or replaces the file).
void write_png16(const std::string& path, const Gray16Image& image);

/// Writes an 8-bit RGB PNG; `rgb` holds width*height*3 bytes, row-major.
void write_png_rgb(const std::string& path, int width, int height,
                   const std::vector<std::uint8_t>& rgb);
/// The same image as PNG bytes in memory; `level`: zlib 0-9 (1: fast).
std::string encode_png_rgb(int width, int height, const std::vector<std::uint8_t>& rgb, int level = 1);

}  // namespace graspflow::sources
