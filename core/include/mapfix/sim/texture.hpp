#pragma once
// Procedural textures of the simulator's materials, evaluated on integer surface coordinates so
// every platform computes the same grey levels.
#include <cstdint>

#include "mapfix/sim/rasterizer.hpp"

namespace mapfix {

// Surface coordinates in units of 1/256 of the material's texture period (a, b in the face plane).
// Returns the grey-level offset in [-contrast, +contrast] added to the albedo before shading.
std::int32_t textureOffset(const Material& material, std::int64_t a_q8, std::int64_t b_q8);

}  // namespace mapfix
