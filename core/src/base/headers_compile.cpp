// base/ is header-only; this file gives the layer a translation unit.
#include "mapfix/base/arena.hpp"
#include "mapfix/base/fixed_vector.hpp"
#include "mapfix/base/image_view.hpp"
#include "mapfix/base/status.hpp"
