// fires/render/image.hpp — 8-bit RGBA images and PNG files (screenshots, snapshots, tests).
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace fires::render {

/// RGBA, 8 bits per channel, rows top to bottom (pixel (0, 0) is the top-left corner).
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;  ///< width·height·4 bytes

  Image() = default;
  Image(int w, int h) : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4, 0) {}
  bool empty() const { return width <= 0 || height <= 0; }
  const std::uint8_t* pixel(int x, int y) const { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
  std::uint8_t* pixel(int x, int y) { return rgba.data() + (static_cast<std::size_t>(y) * width + x) * 4; }
  std::array<int, 3> rgb(int x, int y) const {
    const std::uint8_t* p = pixel(x, y);
    return {p[0], p[1], p[2]};
  }
};

/// A PNG could not be read or written; the message is one sentence naming the file.
class ImageFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The bytes of `image` as an RGBA PNG, encoded for speed (libpng, zlib level 1, the Up row filter:
/// about 5 ms for 960 × 540 instead of 40–65 ms at stb's default level 8 with its per-row filter
/// search; lossless either way; a charger view: 32 KB, stb 37 KB). `path` only names the image in errors.
/// Throws ImageFileError (empty image, encoder failure).
std::vector<std::uint8_t> encode_png(const Image& image, const std::string& path = "image");

/// Writes `bytes` to PATH.tmp-XXXXXX in the folder of `path` and renames it to PATH after a complete
/// write and fsync, so a reader never sees a partial file at PATH.
/// Throws ImageFileError (folder missing or unwritable).
void write_file_atomically(const std::vector<std::uint8_t>& bytes, const std::string& path);

/// encode_png, then write_file_atomically. Throws ImageFileError.
void write_png(const Image& image, const std::string& path);

/// Reads a PNG (any channel count, converted to RGBA). Throws ImageFileError.
Image read_png(const std::string& path);

}  // namespace fires::render
