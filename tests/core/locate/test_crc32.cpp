// The database checksum is zlib's CRC-32 (files written by earlier builds must still load): the
// standard check value, chaining, and agreement with the bit-by-bit definition on random bytes.
#include <cstdint>
#include <cstring>
#include <vector>

#include "mapfix/locate/locate_db.hpp"
#include "mapfix/sim/random.hpp"
#include "mapfix_test.hpp"

namespace mapfix {
namespace {

std::uint32_t crc32BitByBit(const std::uint8_t* data, std::size_t size) {
  std::uint32_t crc = ~0u;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= data[i];
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

}  // namespace

TEST_CASE("locate database checksum: zlib's CRC-32") {
  const char* check = "123456789";
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(check);
  CHECK(crc32(bytes, std::strlen(check)) == 0xCBF43926u);
  CHECK(crc32(bytes, 0) == 0u);
  CHECK(crc32(bytes + 4, 5, crc32(bytes, 4)) == 0xCBF43926u);  // chained over two pieces

  std::vector<std::uint8_t> data(4099);
  SimRandom random(7);
  for (std::uint8_t& b : data) b = std::uint8_t(random.nextU64() >> 56);
  CHECK(crc32(data.data(), data.size()) == crc32BitByBit(data.data(), data.size()));
  data[2048] ^= 0x10;  // one flipped bit changes it
  CHECK(crc32(data.data(), data.size()) == crc32BitByBit(data.data(), data.size()));
  CHECK(crc32(data.data(), data.size()) != crc32BitByBit(data.data(), data.size() - 1));
}

}  // namespace mapfix
