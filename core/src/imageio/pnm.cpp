#include "mapfix/imageio/pnm.hpp"

namespace mapfix {

namespace {

Status fail(const char** reason, const char* text, Status s = Status::kParseError) {
  if (reason != nullptr) *reason = text;
  return s;
}

bool isSpace(std::uint8_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}
bool isDigit(std::uint8_t c) { return c >= '0' && c <= '9'; }

struct Reader {
  Span<const std::uint8_t> s;
  std::size_t pos = 0;
  bool atEnd() const { return pos >= s.size(); }
  std::uint8_t peek() const { return s[pos]; }
  void skipComment() {
    while (!atEnd() && peek() != '\n' && peek() != '\r') ++pos;
  }
  void skipSpaceAndComments() {
    while (!atEnd()) {
      if (peek() == '#') {
        skipComment();
      } else if (isSpace(peek())) {
        ++pos;
      } else {
        return;
      }
    }
  }
};

// A decimal number in [0, limit] ending at whitespace, a comment or the end of the data.
Status readUint(Reader& r, std::uint32_t limit, std::uint32_t* value, const char** reason,
                const char* missing, const char* too_large) {
  r.skipSpaceAndComments();
  if (r.atEnd()) return fail(reason, missing);
  if (!isDigit(r.peek())) return fail(reason, "expected a decimal number");
  std::uint32_t v = 0;
  while (!r.atEnd() && isDigit(r.peek())) {
    const std::uint32_t d = r.peek() - std::uint32_t('0');
    if (d > limit || v > (limit - d) / 10) return fail(reason, too_large);  // v * 10 + d > limit
    v = v * 10 + d;
    ++r.pos;
  }
  if (!r.atEnd() && !isSpace(r.peek()) && r.peek() != '#') return fail(reason, "junk after a number");
  *value = v;
  return Status::kOk;
}

Status readMagic(Reader& r, PnmInfo* info, const char** reason) {
  if (r.s.size() < 2) return fail(reason, "truncated header");
  if (r.s[0] != 'P') return fail(reason, "not a PGM/PPM file (magic P2, P3, P5 or P6)");
  const std::uint8_t m = r.s[1];
  if (m == '1' || m == '4' || m == '7')
    return fail(reason, "PBM and PAM files are not supported", Status::kUnsupported);
  if (m != '2' && m != '3' && m != '5' && m != '6')
    return fail(reason, "not a PGM/PPM file (magic P2, P3, P5 or P6)");
  info->format = static_cast<PnmFormat>(m - '0');
  info->channels = (m == '3' || m == '6') ? 3 : 1;
  r.pos = 2;
  if (r.atEnd()) return fail(reason, "truncated header");
  if (!isSpace(r.peek()) && r.peek() != '#') return fail(reason, "junk after the magic number");
  return Status::kOk;
}

Status readSizes(Reader& r, PnmInfo* info, const char** reason) {
  std::uint32_t w = 0, h = 0, maxval = 0;
  const std::uint32_t side = kPnmMaxSide;
  if (Status s = readUint(r, side, &w, reason, "truncated header (width)", "width too large"); !ok(s))
    return s;
  if (Status s = readUint(r, side, &h, reason, "truncated header (height)", "height too large"); !ok(s))
    return s;
  if (Status s = readUint(r, 65535, &maxval, reason, "truncated header (maxval)", "maxval above 65535");
      !ok(s)) {
    return s;
  }
  if (w == 0 || h == 0) return fail(reason, "zero width or height");
  if (maxval == 0) return fail(reason, "maxval must be 1..65535");
  info->width = static_cast<std::int32_t>(w);
  info->height = static_cast<std::int32_t>(h);
  info->maxval = maxval;
  info->bytes_per_sample = maxval <= 255 ? 1 : 2;
  if (info->sampleCount() > kPnmMaxSamples) return fail(reason, "image too large");
  return Status::kOk;
}

// Exactly one whitespace byte separates maxval from the raster; a comment right after maxval
// ends at its newline, which is then that byte (as netpbm reads it).
Status findRaster(Reader& r, PnmInfo* info, const char** reason) {
  if (!r.atEnd() && r.peek() == '#') r.skipComment();
  if (r.atEnd()) return fail(reason, "truncated: no raster after the header");
  info->raster_offset = r.pos + 1;
  return Status::kOk;
}

bool sameHeader(const PnmInfo& a, const PnmInfo& b) {
  return a.format == b.format && a.width == b.width && a.height == b.height && a.channels == b.channels &&
         a.bytes_per_sample == b.bytes_per_sample && a.maxval == b.maxval &&
         a.raster_offset == b.raster_offset;
}

template <typename T>
Status checkDecodeTarget(Span<const std::uint8_t> file, const PnmInfo& info, Span<T> samples,
                         const char** reason) {
  PnmInfo parsed;
  if (Status s = parsePnmHeader(file, &parsed, reason); !ok(s)) return s;
  if (!sameHeader(parsed, info))
    return fail(reason, "header does not match the file", Status::kInvalidArgument);
  if (info.bytes_per_sample != static_cast<std::int32_t>(sizeof(T))) {
    return fail(reason, "sample size does not match the buffer type", Status::kInvalidArgument);
  }
  if (samples.size() < info.sampleCount())
    return fail(reason, "sample buffer too small", Status::kCapacityExceeded);
  return Status::kOk;
}

template <typename T>
Status decodeAscii(Span<const std::uint8_t> file, const PnmInfo& info, Span<T> samples, const char** reason) {
  Reader r{file, info.raster_offset};
  const std::size_t n = info.sampleCount();
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t v = 0;
    if (Status s = readUint(r, info.maxval, &v, reason, "truncated raster", "sample exceeds maxval"); !ok(s))
      return s;
    samples[i] = static_cast<T>(v);
  }
  return Status::kOk;
}

template <typename T>
Status decodeBinary(Span<const std::uint8_t> file, const PnmInfo& info, Span<T> samples,
                    const char** reason) {
  const std::size_t n = info.sampleCount();
  const std::size_t bps = sizeof(T);
  if (file.size() - info.raster_offset < n * bps) return fail(reason, "truncated raster");
  const std::uint8_t* p = file.data() + info.raster_offset;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t v = bps == 1 ? p[i] : (std::uint32_t(p[2 * i]) << 8) | p[2 * i + 1];  // big-endian
    if (v > info.maxval) return fail(reason, "sample exceeds maxval");
    samples[i] = static_cast<T>(v);
  }
  return Status::kOk;
}

template <typename T>
Status decodeAny(Span<const std::uint8_t> file, const PnmInfo& info, Span<T> samples, const char** reason) {
  if (Status s = checkDecodeTarget(file, info, samples, reason); !ok(s)) return s;
  const Status s =
      info.ascii() ? decodeAscii(file, info, samples, reason) : decodeBinary(file, info, samples, reason);
  if (ok(s) && reason != nullptr) *reason = "ok";
  return s;
}

// Bounded output cursor: stops writing at capacity and remembers that it overflowed.
struct Writer {
  Span<std::uint8_t> out;
  std::size_t pos = 0;
  bool overflow = false;
  void put(std::uint8_t c) {
    if (pos < out.size()) {
      out[pos++] = c;
    } else {
      overflow = true;
    }
  }
  void putUint(std::uint32_t v) {
    char digits[10];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (n > 0) put(static_cast<std::uint8_t>(digits[--n]));
  }
};

bool validForEncoding(const PnmInfo& info) {
  const bool grey = info.format == PnmFormat::kP2 || info.format == PnmFormat::kP5;
  const bool colour = info.format == PnmFormat::kP3 || info.format == PnmFormat::kP6;
  return (grey || colour) && info.channels == (grey ? 1 : 3) && info.width > 0 && info.height > 0 &&
         info.width <= kPnmMaxSide && info.height <= kPnmMaxSide && info.maxval >= 1 &&
         info.maxval <= 65535 && info.sampleCount() <= kPnmMaxSamples;
}

void writeHeader(Writer& w, const PnmInfo& info) {
  w.put('P');
  w.put(static_cast<std::uint8_t>('0' + static_cast<int>(info.format)));
  w.put('\n');
  w.putUint(static_cast<std::uint32_t>(info.width));
  w.put(' ');
  w.putUint(static_cast<std::uint32_t>(info.height));
  w.put('\n');
  w.putUint(info.maxval);
  w.put('\n');
}

template <typename T>
void writeRaster(Writer& w, const PnmInfo& info, Span<const T> samples) {
  const std::size_t n = info.sampleCount();
  const std::size_t per_row = static_cast<std::size_t>(info.width) * static_cast<std::size_t>(info.channels);
  std::size_t line = 0;  // plain formats keep lines under 70 characters
  for (std::size_t i = 0; i < n && !w.overflow; ++i) {
    const std::uint32_t v = samples[i];
    if (!info.ascii()) {
      if (info.maxval > 255) w.put(static_cast<std::uint8_t>(v >> 8));
      w.put(static_cast<std::uint8_t>(v & 0xff));
      continue;
    }
    const std::size_t start = w.pos;
    w.putUint(v);
    line += w.pos - start;
    const bool row_end = (i + 1) % per_row == 0;
    w.put(row_end || line > 63 ? '\n' : ' ');
    line = (row_end || line > 63) ? 0 : line + 1;
  }
}

template <typename T>
Status encodeAny(const PnmInfo& info, Span<const T> samples, Span<std::uint8_t> out, std::size_t* written) {
  *written = 0;
  if (!validForEncoding(info) || samples.size() < info.sampleCount()) return Status::kInvalidArgument;
  for (std::size_t i = 0; i < info.sampleCount(); ++i) {
    if (samples[i] > info.maxval) return Status::kInvalidArgument;
  }
  Writer w{out};
  writeHeader(w, info);
  writeRaster(w, info, samples);
  if (w.overflow) return Status::kCapacityExceeded;
  *written = w.pos;
  return Status::kOk;
}

}  // namespace

Status parsePnmHeader(Span<const std::uint8_t> file, PnmInfo* info, const char** reason) {
  Reader r{file};
  PnmInfo parsed;
  if (Status s = readMagic(r, &parsed, reason); !ok(s)) return s;
  if (Status s = readSizes(r, &parsed, reason); !ok(s)) return s;
  if (Status s = findRaster(r, &parsed, reason); !ok(s)) return s;
  *info = parsed;
  if (reason != nullptr) *reason = "ok";
  return Status::kOk;
}

Status decodePnm(Span<const std::uint8_t> file, const PnmInfo& info, Span<std::uint8_t> samples,
                 const char** reason) {
  return decodeAny(file, info, samples, reason);
}

Status decodePnm(Span<const std::uint8_t> file, const PnmInfo& info, Span<std::uint16_t> samples,
                 const char** reason) {
  return decodeAny(file, info, samples, reason);
}

std::size_t pnmEncodedSizeBound(const PnmInfo& info) {
  const std::size_t per_sample = info.ascii() ? 6 : (info.maxval > 255 ? 2 : 1);
  return 32 + info.sampleCount() * per_sample;
}

Status encodePnm(const PnmInfo& info, Span<const std::uint8_t> samples, Span<std::uint8_t> out,
                 std::size_t* written) {
  return encodeAny(info, samples, out, written);
}

Status encodePnm(const PnmInfo& info, Span<const std::uint16_t> samples, Span<std::uint8_t> out,
                 std::size_t* written) {
  return encodeAny(info, samples, out, written);
}

}  // namespace mapfix
