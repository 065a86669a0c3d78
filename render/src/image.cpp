#include "fires/render/image.hpp"

#include <fcntl.h>
#include <png.h>
#include <sys/stat.h>
#include <stb_image.h>
#include <unistd.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace fires::render {

namespace {
void append_png_bytes(png_structp png, png_bytep data, png_size_t size) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(png_get_io_ptr(png));
  out->insert(out->end(), data, data + size);
}
void flush_nothing(png_structp) {}
[[noreturn]] void png_failed(png_structp png, png_const_charp) { std::longjmp(png_jmpbuf(png), 1); }
void png_warned(png_structp, png_const_charp) {}

// False when libpng reported an error (by a longjmp back here); no object with a destructor lives in
// this frame, so the jump skips nothing.
bool encode_rows(png_structp png, png_infop info, const Image& image, png_bytep* rows, std::vector<std::uint8_t>* out) {
  if (setjmp(png_jmpbuf(png)) != 0) return false;
  png_set_write_fn(png, out, append_png_bytes, flush_nothing);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width), static_cast<png_uint_32>(image.height), 8,
               PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  png_write_info(png, info);
  png_write_image(png, rows);
  png_write_end(png, info);
  return true;
}
}  // namespace

std::vector<std::uint8_t> encode_png(const Image& image, const std::string& path) {
  if (image.empty() || image.rgba.size() != static_cast<std::size_t>(image.width) * image.height * 4)
    throw ImageFileError("cannot write '" + path + "': the image is empty or its size does not match its pixels.");
  std::vector<std::uint8_t> bytes;
  bytes.reserve(image.rgba.size() / 8);  // a rendered view compresses to about 1/16 of its pixels
  std::vector<png_bytep> rows(static_cast<std::size_t>(image.height));
  for (int y = 0; y < image.height; ++y) rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(image.pixel(0, y));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, png_failed, png_warned);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  const bool ok = png && info && encode_rows(png, info, image, rows.data(), &bytes);
  png_destroy_write_struct(png ? &png : nullptr, info ? &info : nullptr);
  if (!ok) throw ImageFileError("cannot encode the PNG for '" + path + "'.");
  return bytes;
}

void write_file_atomically(const std::vector<std::uint8_t>& bytes, const std::string& path) {
  const std::filesystem::path target(path);
  const std::filesystem::path folder = target.has_parent_path() ? target.parent_path() : std::filesystem::path(".");
  std::string temp = (folder / (target.filename().string() + ".tmp-XXXXXX")).string();
  const int fd = ::mkstemp(temp.data());
  if (fd < 0)
    throw ImageFileError("cannot write '" + path + "': " + std::strerror(errno) + " (folder '" + folder.string() +
                         "').");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(temp.c_str());
      throw ImageFileError("cannot write '" + path + "': " + why + ".");
    }
    done += static_cast<std::size_t>(n);
  }
  ::fchmod(fd, 0644);
  if (::fsync(fd) != 0 || ::close(fd) != 0 || ::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(temp.c_str());
    throw ImageFileError("cannot write '" + path + "': " + why + ".");
  }
}

void write_png(const Image& image, const std::string& path) { write_file_atomically(encode_png(image, path), path); }

Image read_png(const std::string& path) {
  int w = 0, h = 0, channels = 0;
  unsigned char* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
  if (!data) {
    const char* why = stbi_failure_reason();
    throw ImageFileError("cannot read the image '" + path + "': " + (why ? why : "unknown error") + ".");
  }
  Image image(w, h);
  std::memcpy(image.rgba.data(), data, image.rgba.size());
  stbi_image_free(data);
  return image;
}

}  // namespace fires::render
