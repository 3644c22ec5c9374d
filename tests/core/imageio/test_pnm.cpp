#include <cstdint>
#include <string>
#include <vector>

#include "alloc_counter.hpp"
#include "mapfix/imageio/pnm.hpp"
#include "mapfix_test.hpp"

using namespace mapfix;

namespace {
Span<const std::uint8_t> bytes(const std::string& s) {
  return Span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
}

struct Parsed {
  Status status;
  std::string reason;
  PnmInfo info;
};

Parsed parse(const std::string& file) {
  Parsed p;
  const char* reason = nullptr;
  p.status = parsePnmHeader(bytes(file), &p.info, &reason);
  p.reason = reason != nullptr ? reason : "(null)";
  return p;
}

// Header parse then decode into a vector of the header's sample type; returns the status and
// the samples widened to 32 bits.
Status decodeAll(const std::string& file, std::vector<std::uint32_t>* out, std::string* reason_out) {
  PnmInfo info;
  const char* reason = nullptr;
  Status s = parsePnmHeader(bytes(file), &info, &reason);
  if (ok(s)) {
    if (info.bytes_per_sample == 1) {
      std::vector<std::uint8_t> v(info.sampleCount());
      s = decodePnm(bytes(file), info, Span<std::uint8_t>(v), &reason);
      out->assign(v.begin(), v.end());
    } else {
      std::vector<std::uint16_t> v(info.sampleCount());
      s = decodePnm(bytes(file), info, Span<std::uint16_t>(v), &reason);
      out->assign(v.begin(), v.end());
    }
  }
  *reason_out = reason != nullptr ? reason : "(null)";
  return s;
}
}  // namespace

TEST_CASE("header: all four formats, sizes, sample size and raster offset") {
  Parsed p = parse("P5\n3 2\n255\nabcdef");
  REQUIRE(p.status == Status::kOk);
  CHECK(p.info.format == PnmFormat::kP5);
  CHECK(p.info.width == 3);
  CHECK(p.info.height == 2);
  CHECK(p.info.channels == 1);
  CHECK(p.info.bytes_per_sample == 1);
  CHECK(p.info.raster_offset == 11);
  p = parse("P6 1 1 65535 ......");
  REQUIRE(p.status == Status::kOk);
  CHECK(p.info.channels == 3);
  CHECK(p.info.bytes_per_sample == 2);
  CHECK(p.info.sampleCount() == 3);
  CHECK(parse("P2\n1 1\n15\n7\n").info.format == PnmFormat::kP2);
  CHECK(parse("P3\n1 1\n256\n7 8 9\n").info.bytes_per_sample == 2);
}

TEST_CASE("header comments where netpbm allows them, including right after maxval") {
  Parsed p = parse("P5#c\n# a comment\n3#w\n 2 # h\n255#m\nabcdef");
  REQUIRE(p.status == Status::kOk);
  CHECK(p.info.width == 3);
  CHECK(p.info.height == 2);
  CHECK(p.info.raster_offset == std::string("P5#c\n# a comment\n3#w\n 2 # h\n255#m\n").size());
}

TEST_CASE("malformed headers give kParseError with a reason") {
  const char* cases[] = {"",
                         "P",
                         "Q5 1 1 255 x",
                         "P9 1 1 255 x",
                         "P5",
                         "P5x 1 1 255 x",
                         "P5 1",
                         "P5 1 1",
                         "P5 1 1 255",
                         "P5 0 1 255 x",
                         "P5 1 0 255 x",
                         "P5 1 1 0 x",
                         "P5 1 1 65536 x",
                         "P5 -1 1 255 x",
                         "P5 1a 1 255 x",
                         "P5 99999999999999999999 1 255 x",
                         "P5 32769 1 255 x",
                         "P5 32768 32768 255 x",
                         "P5 1 1 255#no newline"};
  for (const char* c : cases) {
    INFO("input: " << c);
    const Parsed p = parse(c);
    CHECK(p.status == Status::kParseError);
    CHECK(p.reason != "ok");
    CHECK(p.reason != "(null)");
  }
  CHECK(parse("P5 1 1 65536 x").reason == "maxval above 65535");
  CHECK(parse("P5 32768 32768 255 x").reason == "image too large");
  CHECK(parse("P4 1 1 x").status == Status::kUnsupported);
}

TEST_CASE("decode P5 and P6, 8 and 16 bit big-endian") {
  std::vector<std::uint32_t> s;
  std::string reason;
  REQUIRE(decodeAll("P5\n3 1\n255\n\x01\x02\xff", &s, &reason) == Status::kOk);
  CHECK(s == std::vector<std::uint32_t>{1, 2, 255});
  REQUIRE(decodeAll(std::string("P5\n2 1\n65535\n\x12\x34\xff\x00", 17), &s, &reason) == Status::kOk);
  CHECK(s == std::vector<std::uint32_t>{0x1234, 0xff00});
  REQUIRE(decodeAll(std::string("P6\n1 1\n1000\n\x00\x01\x03\xe8\x00\x00", 18), &s, &reason) == Status::kOk);
  CHECK(s == std::vector<std::uint32_t>{1, 1000, 0});
  // Trailing bytes (a second image in the stream) are left alone.
  REQUIRE(decodeAll("P5 1 1 255 zP5 1 1 255 y", &s, &reason) == Status::kOk);
  CHECK(s == std::vector<std::uint32_t>{'z'});
}

TEST_CASE("decode P2 and P3 with comments in the raster") {
  std::vector<std::uint32_t> s;
  std::string reason;
  REQUIRE(decodeAll("P2\n2 2\n300\n0 300\n# row 2\n7\t65", &s, &reason) == Status::kOk);
  CHECK(s == std::vector<std::uint32_t>{0, 300, 7, 65});
  REQUIRE(decodeAll("P3 1 2 9\n1 2 3 4 5 6\n", &s, &reason) == Status::kOk);
  CHECK(s == std::vector<std::uint32_t>{1, 2, 3, 4, 5, 6});
}

TEST_CASE("malformed rasters give kParseError with a reason") {
  std::vector<std::uint32_t> s;
  std::string reason;
  CHECK(decodeAll("P5 2 2 255 abc", &s, &reason) == Status::kParseError);
  CHECK(reason == "truncated raster");
  CHECK(decodeAll("P5 2 1 65535 abc", &s, &reason) == Status::kParseError);
  CHECK(decodeAll("P5 1 1 100 \xc8", &s, &reason) == Status::kParseError);
  CHECK(reason == "sample exceeds maxval");
  CHECK(decodeAll("P2 2 1 255 1", &s, &reason) == Status::kParseError);
  CHECK(reason == "truncated raster");
  CHECK(decodeAll("P2 2 1 255 1 256", &s, &reason) == Status::kParseError);
  CHECK(reason == "sample exceeds maxval");
  CHECK(decodeAll("P2 2 1 255 1 2x", &s, &reason) == Status::kParseError);
  CHECK(decodeAll("P3 1 1 255 1 -2 3", &s, &reason) == Status::kParseError);
  CHECK(decodeAll("P2 1 1 1 5", &s, &reason) == Status::kParseError);
}

TEST_CASE("decode refuses wrong buffers and a header that is not the file's") {
  const std::string file = "P5 2 2 255 abcd";
  PnmInfo info;
  const char* reason = nullptr;
  REQUIRE(parsePnmHeader(bytes(file), &info, &reason) == Status::kOk);
  std::uint8_t small[3];
  CHECK(decodePnm(bytes(file), info, Span<std::uint8_t>(small), &reason) == Status::kCapacityExceeded);
  std::uint16_t wide[4];
  CHECK(decodePnm(bytes(file), info, Span<std::uint16_t>(wide), &reason) == Status::kInvalidArgument);
  PnmInfo forged = info;
  forged.height = 100;  // would read past the end if trusted
  std::uint8_t big[200];
  CHECK(decodePnm(bytes(file), forged, Span<std::uint8_t>(big), &reason) == Status::kInvalidArgument);
}

TEST_CASE("encode then decode round-trips every format and sample size, without allocating") {
  const std::uint16_t samples[] = {0, 1, 200, 255, 1000, 65535, 7, 9, 4000, 12, 13, 14};
  struct Case {
    PnmFormat format;
    int channels;
    std::uint32_t maxval;
  };
  const Case cases[] = {{PnmFormat::kP5, 1, 65535}, {PnmFormat::kP6, 3, 65535}, {PnmFormat::kP2, 1, 65535},
                        {PnmFormat::kP3, 3, 65535}, {PnmFormat::kP5, 1, 255},   {PnmFormat::kP3, 3, 255}};
  for (const Case& c : cases) {
    PnmInfo info;
    info.format = c.format;
    info.channels = c.channels;
    info.maxval = c.maxval;
    info.width = c.channels == 1 ? 4 : 2;
    info.height = c.channels == 1 ? 3 : 2;
    std::uint16_t in[12];
    for (int i = 0; i < 12; ++i)
      in[i] = static_cast<std::uint16_t>(c.maxval == 255 ? samples[i] % 256 : samples[i]);
    std::uint8_t file[256];
    std::uint16_t back[12] = {};
    std::size_t written = 0;
    PnmInfo parsed;
    const char* reason = nullptr;
    mapfix::test::AllocationScope scope;
    const Status enc = encodePnm(info, Span<const std::uint16_t>(in, info.sampleCount()),
                                 Span<std::uint8_t>(file), &written);
    const Status hdr = parsePnmHeader(Span<const std::uint8_t>(file, written), &parsed, &reason);
    Status dec = Status::kOk;
    if (parsed.bytes_per_sample == 2) {
      dec = decodePnm(Span<const std::uint8_t>(file, written), parsed, Span<std::uint16_t>(back), &reason);
    } else {
      std::uint8_t narrow[12];
      dec = decodePnm(Span<const std::uint8_t>(file, written), parsed, Span<std::uint8_t>(narrow), &reason);
      for (int i = 0; i < 12; ++i) back[i] = narrow[i];
    }
    const std::size_t allocations = scope.count();
    CHECK(enc == Status::kOk);
    CHECK(hdr == Status::kOk);
    CHECK(dec == Status::kOk);
    CHECK(allocations == 0);
    CHECK(written <= pnmEncodedSizeBound(info));
    CHECK(parsed.width == info.width);
    CHECK(parsed.format == info.format);
    for (std::size_t i = 0; i < info.sampleCount(); ++i) CHECK(back[i] == in[i]);
  }
}

TEST_CASE("encode refuses a too-small buffer, bad descriptions and samples above maxval") {
  PnmInfo info;
  info.format = PnmFormat::kP5;
  info.width = 2;
  info.height = 2;
  info.maxval = 255;
  const std::uint8_t in[4] = {1, 2, 3, 4};
  std::uint8_t out[64];
  std::size_t written = 99;
  CHECK(encodePnm(info, Span<const std::uint8_t>(in), Span<std::uint8_t>(out, 12), &written) ==
        Status::kCapacityExceeded);
  CHECK(written == 0);
  CHECK(encodePnm(info, Span<const std::uint8_t>(in), Span<std::uint8_t>(out), &written) == Status::kOk);
  CHECK(std::string(reinterpret_cast<const char*>(out), written) ==
        std::string("P5\n2 2\n255\n\x01\x02\x03\x04"));
  info.maxval = 3;
  CHECK(encodePnm(info, Span<const std::uint8_t>(in), Span<std::uint8_t>(out), &written) ==
        Status::kInvalidArgument);
  info.maxval = 255;
  info.channels = 3;  // P5 is grey
  CHECK(encodePnm(info, Span<const std::uint8_t>(in), Span<std::uint8_t>(out), &written) ==
        Status::kInvalidArgument);
  info.channels = 1;
  info.width = 0;
  CHECK(encodePnm(info, Span<const std::uint8_t>(in), Span<std::uint8_t>(out), &written) ==
        Status::kInvalidArgument);
}

TEST_CASE("plain-format lines stay under 70 characters") {
  PnmInfo info;
  info.format = PnmFormat::kP2;
  info.width = 100;
  info.height = 2;
  info.maxval = 65535;
  std::vector<std::uint16_t> in(200, 65535);
  std::vector<std::uint8_t> out(pnmEncodedSizeBound(info));
  std::size_t written = 0;
  REQUIRE(encodePnm(info, Span<const std::uint16_t>(in), Span<std::uint8_t>(out), &written) == Status::kOk);
  std::size_t line = 0, longest = 0;
  for (std::size_t i = 0; i < written; ++i) {
    line = out[i] == '\n' ? 0 : line + 1;
    longest = std::max(longest, line);
  }
  CHECK(longest < 70);
}
