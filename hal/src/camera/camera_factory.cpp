#include <errno.h>

#include "mapfix/hal/camera.hpp"
#include "mapfix/hal/files_camera.hpp"
#include "mapfix/hal/libcamera_camera.hpp"
#include "mapfix/hal/v4l2_camera.hpp"

namespace mapfix::hal {

int makeCameraSource(const std::string& spec, std::unique_ptr<CameraSource>* out) {
  const std::size_t colon = spec.find(':');
  if (colon == std::string::npos) return -EINVAL;
  const std::string scheme = spec.substr(0, colon);
  const std::string rest = spec.substr(colon + 1);
  if (scheme == "v4l2") {
    if (rest.empty()) return -EINVAL;
    *out = std::make_unique<V4l2Camera>(rest);
    return 0;
  }
  if (scheme == "libcamera") {
#if MAPFIX_HAVE_LIBCAMERA
    *out = std::make_unique<LibcameraCamera>(rest);
    return 0;
#else
    return -ENOTSUP;
#endif
  }
  if (scheme == "files") {
    std::string probe(rest.size() + 32, '\0');
    if (formatFrameName(rest.c_str(), 0, &probe[0], probe.size()) < 0) return -EINVAL;
    *out = std::make_unique<FilesCamera>(rest);
    return 0;
  }
  return -EINVAL;
}

}  // namespace mapfix::hal
