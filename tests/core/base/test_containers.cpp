#include "mapfix_test.hpp"

#include <cstdint>
#include <cstddef>
#include <string>

#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/status.hpp"

using namespace mapfix;

namespace {
// A capacity-free consumer: the point of IVector is that this is not a template on N.
Status fill(IVector<int>& out, int n) {
  out.clear();
  for (int i = 0; i < n; ++i) {
    if (Status s = out.append(i); !ok(s)) return s;
  }
  return Status::kOk;
}
int sum(Span<const int> xs) {
  int s = 0;
  for (int x : xs) s += x;
  return s;
}
}  // namespace

TEST_CASE("FixedVector refuses pushes past capacity and keeps its contents") {
  FixedVector<int, 4> v;
  CHECK(ok(fill(v, 4)));
  CHECK(v.full());
  CHECK(fill(v, 5) == Status::kCapacityExceeded);
  CHECK(v.size() == 4);
  CHECK(sum(v.span()) == 0 + 1 + 2 + 3);
  v.eraseUnordered(0);
  CHECK(v.size() == 3);
  CHECK(v[0] == 3);
  FixedVector<int, 4> copy = v;
  CHECK(copy.size() == 3);
  CHECK(copy.data() != v.data());
}

TEST_CASE("Result carries a value or an error, never success without a value") {
  Result<int> good = 7;
  CHECK(good.ok());
  CHECK(*good == 7);
  Result<int> bad = Status::kDegenerate;
  CHECK_FALSE(bad.ok());
  CHECK(bad.status() == Status::kDegenerate);
  CHECK(bad.valueOr(-1) == -1);
  Result<int> misuse = Status::kOk;
  CHECK_FALSE(misuse.ok());
  CHECK(std::string(statusString(Status::kCapacityExceeded)) == "capacity exceeded");
}

TEST_CASE("Arena aligns, reports overflow, and releases to a mark") {
  alignas(16) unsigned char memory[256];
  Arena arena(memory, sizeof memory);
  Span<std::uint8_t> a = arena.allocate<std::uint8_t>(3);
  Span<double> b = arena.allocate<double>(4);
  REQUIRE(a.size() == 3);
  REQUIRE(b.size() == 4);
  CHECK(reinterpret_cast<std::uintptr_t>(b.data()) % alignof(double) == 0);
  CHECK(b[0] == 0.0);
  const std::size_t mark = arena.mark();
  CHECK(arena.allocate<double>(1000).empty());
  CHECK(arena.failed());
  CHECK(arena.used() == mark);
  Span<int> c = arena.allocate<int>(2);
  CHECK(c.size() == 2);
  arena.release(mark);
  CHECK(arena.used() == mark);
  CHECK(arena.highWater() >= mark + 2 * sizeof(int));
  Arena huge(memory, sizeof memory);
  CHECK(huge.allocate<double>(SIZE_MAX / 4).empty());  // n * sizeof(T) would wrap to a small size
  CHECK(huge.failed());
  ExternalVector<int> ev(arena.allocate<int>(2));
  CHECK(ev.push_back(1));
  CHECK(ev.push_back(2));
  CHECK_FALSE(ev.push_back(3));
}

TEST_CASE("ImageView with an odd stride addresses rows and clamps sub-views") {
  std::uint8_t pixels[5 * 3] = {};
  ImageU8 img(pixels, 3, 3, 5);
  img.at(2, 1) = 9;
  CHECK(pixels[1 * 5 + 2] == 9);
  CHECK(img.valid());
  CHECK_FALSE(ImageU8(pixels, 6, 3, 5).valid());
  ConstImageU8 view = img;
  ConstImageU8 sub = view.sub(1, 1, 10, 10);
  CHECK(sub.width == 2);
  CHECK(sub.height == 2);
  CHECK(sub.at(1, 0) == 9);
  CHECK_FALSE(view.sub(5, 5, 2, 2).valid());
}
