#include "mapfix/io/image_file.hpp"

#include <png.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "mapfix/imageio/pnm.hpp"

namespace mapfix::io {

namespace {

constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
constexpr std::uint32_t kMaxPngSide = 1u << 15;  // same cap as the PNM codec

bool fail(std::string* error, const std::string& message) {
  if (error != nullptr) *error = message;
  return false;
}

bool isPng(const std::vector<std::uint8_t>& bytes) {
  return bytes.size() >= 8 && std::memcmp(bytes.data(), kPngSignature, 8) == 0;
}

bool hostIsLittleEndian() {
  const std::uint16_t one = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

// ---- PNG. libpng reports errors by longjmp, so the functions that call it keep no C++ object
// with a destructor in their own frame: buffers live in the caller and are passed in.

struct PngState {
  const std::uint8_t* data = nullptr;  // reading
  std::size_t size = 0, pos = 0;
  std::vector<std::uint8_t>* out = nullptr;  // writing
  char message[160] = "libpng error";
};

void pngError(png_structp png, png_const_charp message) {
  auto* s = static_cast<PngState*>(png_get_error_ptr(png));
  std::snprintf(s->message, sizeof(s->message), "%s", message);
  png_longjmp(png, 1);
}

void pngWarning(png_structp, png_const_charp) {}

void pngRead(png_structp png, png_bytep out, png_size_t n) {
  auto* s = static_cast<PngState*>(png_get_io_ptr(png));
  if (n > s->size - s->pos) png_error(png, "truncated PNG data");
  std::memcpy(out, s->data + s->pos, n);
  s->pos += n;
}

void pngWrite(png_structp png, png_bytep data, png_size_t n) {
  auto* s = static_cast<PngState*>(png_get_io_ptr(png));
  s->out->insert(s->out->end(), data, data + n);
}

void pngFlush(png_structp) {}

struct PngRaster {
  std::uint32_t width = 0, height = 0;
  int channels = 0, bit_depth = 0;
  std::vector<std::uint8_t> bytes;  // rows back to back, 16-bit samples in host order
  std::vector<png_bytep> rows;
};

void pngPrepareRows(PngRaster* r, std::size_t row_bytes) {
  r->bytes.resize(row_bytes * r->height);
  r->rows.resize(r->height);
  for (std::uint32_t y = 0; y < r->height; ++y) r->rows[y] = r->bytes.data() + row_bytes * y;
}

bool pngDecodeRaw(PngState* state, PngRaster* r) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, state, pngError, pngWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, state, pngRead);
  png_set_user_limits(png, kMaxPngSide, kMaxPngSide);
  png_read_info(png, info);
  png_set_expand(png);  // palette -> RGB, grey below 8 bit -> 8 bit, tRNS -> alpha
  if (png_get_bit_depth(png, info) == 16 && hostIsLittleEndian()) png_set_swap(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  r->width = png_get_image_width(png, info);
  r->height = png_get_image_height(png, info);
  r->channels = png_get_channels(png, info);
  r->bit_depth = png_get_bit_depth(png, info);
  pngPrepareRows(r, png_get_rowbytes(png, info));
  png_read_image(png, r->rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

bool pngEncodeRaw(PngState* state, PngRaster* r) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, state, pngError, pngWarning);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  static constexpr int kColorTypes[] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                        PNG_COLOR_TYPE_RGB_ALPHA};
  png_set_write_fn(png, state, pngWrite, pngFlush);
  png_set_IHDR(png, info, r->width, r->height, r->bit_depth, kColorTypes[r->channels], PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (r->bit_depth == 16 && hostIsLittleEndian()) png_set_swap(png);
  png_write_image(png, r->rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool decodePng(const std::vector<std::uint8_t>& bytes, Image* image, std::string* error) {
  PngState state;
  state.data = bytes.data();
  state.size = bytes.size();
  PngRaster r;
  if (!pngDecodeRaw(&state, &r)) return fail(error, std::string("PNG: ") + state.message);
  image->width = static_cast<std::int32_t>(r.width);
  image->height = static_cast<std::int32_t>(r.height);
  image->channels = r.channels;
  image->maxval = r.bit_depth == 16 ? 65535 : 255;
  image->samples.resize(image->sampleCount());
  for (std::size_t i = 0; i < image->samples.size(); ++i) {
    if (r.bit_depth == 16) {
      std::memcpy(&image->samples[i], r.bytes.data() + 2 * i, 2);
    } else {
      image->samples[i] = r.bytes[i];
    }
  }
  return true;
}

// ---- Netpbm through core's codec.

template <typename T>
bool decodePnmSamples(const std::vector<std::uint8_t>& bytes, const PnmInfo& info, Image* image,
                      std::string* error) {
  std::vector<T> samples(info.sampleCount());
  const char* reason = nullptr;
  if (!ok(decodePnm(Span<const std::uint8_t>(bytes), info, Span<T>(samples), &reason))) {
    return fail(error, std::string("PNM: ") + reason);
  }
  image->samples.assign(samples.begin(), samples.end());
  return true;
}

bool decodePnmBytes(const std::vector<std::uint8_t>& bytes, Image* image, std::string* error) {
  PnmInfo info;
  const char* reason = nullptr;
  if (!ok(parsePnmHeader(Span<const std::uint8_t>(bytes), &info, &reason)))
    return fail(error, std::string("PNM: ") + reason);
  image->width = info.width;
  image->height = info.height;
  image->channels = info.channels;
  image->maxval = info.maxval;
  return info.bytes_per_sample == 1 ? decodePnmSamples<std::uint8_t>(bytes, info, image, error)
                                    : decodePnmSamples<std::uint16_t>(bytes, info, image, error);
}

bool validImage(const Image& image, std::string* error) {
  if (image.width <= 0 || image.height <= 0 || image.channels < 1 || image.channels > 4 ||
      image.maxval == 0 || image.maxval > 65535 || image.samples.size() != image.sampleCount()) {
    return fail(error, "invalid image description (size, channels, maxval or sample count)");
  }
  return true;
}

std::string lowerExtension(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  const std::size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
  return ext;
}

}  // namespace

bool readFileBytes(const std::string& path, std::vector<std::uint8_t>* bytes, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return fail(error, path + ": " + std::strerror(errno));
  bytes->clear();
  std::uint8_t buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof(buffer), f)) > 0) bytes->insert(bytes->end(), buffer, buffer + n);
  const bool read_error = std::ferror(f) != 0;
  std::fclose(f);
  return read_error ? fail(error, path + ": read error") : true;
}

bool writeFileBytes(const std::string& path, const std::vector<std::uint8_t>& bytes, std::string* error) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return fail(error, path + ": " + std::strerror(errno));
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const bool closed = std::fclose(f) == 0;
  return (written && closed) ? true : fail(error, path + ": write error");
}

bool decodeImage(const std::vector<std::uint8_t>& bytes, Image* image, std::string* error) {
  return isPng(bytes) ? decodePng(bytes, image, error) : decodePnmBytes(bytes, image, error);
}

bool readImage(const std::string& path, Image* image, std::string* error) {
  std::vector<std::uint8_t> bytes;
  if (!readFileBytes(path, &bytes, error)) return false;
  if (decodeImage(bytes, image, error)) return true;
  if (error != nullptr) *error = path + ": " + *error;
  return false;
}

bool encodePnmFile(const Image& image, std::vector<std::uint8_t>* bytes, std::string* error) {
  if (!validImage(image, error)) return false;
  if (image.channels != 1 && image.channels != 3)
    return fail(error, "PNM holds 1 (grey) or 3 (RGB) channels only");
  PnmInfo info;
  info.format = image.channels == 1 ? PnmFormat::kP5 : PnmFormat::kP6;
  info.width = image.width;
  info.height = image.height;
  info.channels = image.channels;
  info.maxval = image.maxval;
  bytes->resize(pnmEncodedSizeBound(info));
  std::size_t written = 0;
  const Status s =
      encodePnm(info, Span<const std::uint16_t>(image.samples), Span<std::uint8_t>(*bytes), &written);
  if (!ok(s)) return fail(error, std::string("PNM encode: ") + statusString(s));
  bytes->resize(written);
  return true;
}

bool encodePng(const Image& image, std::vector<std::uint8_t>* bytes, std::string* error) {
  if (!validImage(image, error)) return false;
  PngRaster r;
  r.width = static_cast<std::uint32_t>(image.width);
  r.height = static_cast<std::uint32_t>(image.height);
  r.channels = image.channels;
  r.bit_depth = image.maxval > 255 ? 16 : 8;
  const double full = r.bit_depth == 16 ? 65535.0 : 255.0;
  pngPrepareRows(&r, static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.channels) *
                         static_cast<std::size_t>(r.bit_depth / 8));
  for (std::size_t i = 0; i < image.samples.size(); ++i) {
    const auto v = static_cast<std::uint16_t>(
        std::lround(std::min<double>(image.samples[i], image.maxval) * full / image.maxval));
    if (r.bit_depth == 16) {
      std::memcpy(r.bytes.data() + 2 * i, &v, 2);
    } else {
      r.bytes[i] = static_cast<std::uint8_t>(v);
    }
  }
  PngState state;
  state.out = bytes;
  bytes->clear();
  return pngEncodeRaw(&state, &r) ? true : fail(error, std::string("PNG encode: ") + state.message);
}

bool writeImage(const std::string& path, const Image& image, std::string* error) {
  std::vector<std::uint8_t> bytes;
  const bool encoded =
      lowerExtension(path) == "png" ? encodePng(image, &bytes, error) : encodePnmFile(image, &bytes, error);
  if (!encoded) {
    if (error != nullptr) *error = path + ": " + *error;
    return false;
  }
  return writeFileBytes(path, bytes, error);
}

GreyImage toGrey(const Image& image) {
  GreyImage grey;
  grey.width = image.width;
  grey.height = image.height;
  grey.pixels.resize(static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height));
  const double maxval = image.maxval > 0 ? image.maxval : 1.0;
  const std::size_t c = static_cast<std::size_t>(image.channels);
  for (std::size_t i = 0; i < grey.pixels.size(); ++i) {
    const std::uint16_t* s = image.samples.data() + i * c;
    const double luma = c >= 3 ? 0.299 * s[0] + 0.587 * s[1] + 0.114 * s[2] : s[0];
    grey.pixels[i] = static_cast<std::uint8_t>(std::lround(std::min(255.0, luma * 255.0 / maxval)));
  }
  return grey;
}

bool readGrey(const std::string& path, GreyImage* grey, std::string* error) {
  Image image;
  if (!readImage(path, &image, error)) return false;
  *grey = toGrey(image);
  return true;
}

Image fromGrey(ConstImageU8 grey) {
  Image image;
  image.width = grey.width;
  image.height = grey.height;
  image.channels = 1;
  image.maxval = 255;
  image.samples.reserve(grey.pixelCount());
  for (int y = 0; y < grey.height; ++y)
    image.samples.insert(image.samples.end(), grey.row(y), grey.row(y) + grey.width);
  return image;
}

}  // namespace mapfix::io
