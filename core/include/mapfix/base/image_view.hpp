#pragma once
// A non-owning 2D view: width x height elements, rows `stride` elements apart (stride >= width;
// V4L2's bytesperline for 8-bit luma). Pixel (x, y) is column x, row y; pixel centres are at
// integer coordinates (docs/ARCHITECTURE.md, "Frames").
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace mapfix {

template <typename T>
struct ImageView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride = 0;  // elements between the starts of consecutive rows

  constexpr ImageView() = default;
  constexpr ImageView(T* d, int w, int h, std::ptrdiff_t s) : data(d), width(w), height(h), stride(s) {}
  constexpr ImageView(T* d, int w, int h) : data(d), width(w), height(h), stride(w) {}
  // A view of T converts to a view of const T.
  template <typename U, typename = std::enable_if_t<std::is_same<const U, T>::value>>
  constexpr ImageView(const ImageView<U>& o) : data(o.data), width(o.width), height(o.height), stride(o.stride) {}  // NOLINT

  constexpr bool valid() const { return data != nullptr && width > 0 && height > 0 && stride >= width; }
  constexpr bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  constexpr T* row(int y) const { return data + y * stride; }
  constexpr T& at(int x, int y) const { return data[y * stride + x]; }
  constexpr std::size_t pixelCount() const { return std::size_t(width) * std::size_t(height); }

  // A rectangle inside this view, clamped to it; empty (invalid) when it does not overlap.
  constexpr ImageView sub(int x0, int y0, int w, int h) const {
    if (x0 < 0) { w += x0; x0 = 0; }
    if (y0 < 0) { h += y0; y0 = 0; }
    if (x0 + w > width) w = width - x0;
    if (y0 + h > height) h = height - y0;
    if (w <= 0 || h <= 0) return ImageView();
    return ImageView(data + y0 * stride + x0, w, h, stride);
  }
};

using ImageU8 = ImageView<std::uint8_t>;
using ConstImageU8 = ImageView<const std::uint8_t>;

}  // namespace mapfix
