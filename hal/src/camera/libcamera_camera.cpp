#include "mapfix/hal/libcamera_camera.hpp"

#include <errno.h>

#if MAPFIX_HAVE_LIBCAMERA
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <libcamera/libcamera.h>
#include <vector>
#endif

namespace mapfix::hal {

#if MAPFIX_HAVE_LIBCAMERA
namespace lc = libcamera;

namespace {
// libcamera allows one CameraManager per process; it is started on first use and kept.
lc::CameraManager* manager(int* err) {
  static std::unique_ptr<lc::CameraManager> cm;
  static int start_err = 0;
  if (!cm) {
    cm = std::make_unique<lc::CameraManager>();
    start_err = cm->start();
  }
  *err = start_err;
  return start_err == 0 ? cm.get() : nullptr;
}

lc::PixelFormat toLibcamera(PixelFormat f) {
  switch (f) {
    case PixelFormat::kGrey: return lc::formats::R8;
    case PixelFormat::kYuyv: return lc::formats::YUYV;
    case PixelFormat::kNv12: return lc::formats::NV12;
    case PixelFormat::kYu12: return lc::formats::YUV420;
    case PixelFormat::kUnknown: break;
  }
  return lc::PixelFormat();
}

PixelFormat fromLibcamera(const lc::PixelFormat& f) {
  if (f == lc::formats::R8) return PixelFormat::kGrey;
  if (f == lc::formats::YUYV) return PixelFormat::kYuyv;
  if (f == lc::formats::NV12) return PixelFormat::kNv12;
  if (f == lc::formats::YUV420) return PixelFormat::kYu12;
  return PixelFormat::kUnknown;
}

// Single-producer (libcamera's thread) single-consumer (acquire) ring of completed requests.
class RequestRing {
 public:
  static constexpr unsigned kCapacity = 32;
  bool push(lc::Request* r) {
    const unsigned h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) == kCapacity) return false;
    slots_[h % kCapacity] = r;
    head_.store(h + 1, std::memory_order_release);
    return true;
  }
  lc::Request* pop() {
    const unsigned t = tail_.load(std::memory_order_relaxed);
    if (t == head_.load(std::memory_order_acquire)) return nullptr;
    lc::Request* r = slots_[t % kCapacity];
    tail_.store(t + 1, std::memory_order_release);
    return r;
  }

 private:
  lc::Request* slots_[kCapacity] = {};
  std::atomic<unsigned> head_{0}, tail_{0};
};
}  // namespace

struct LibcameraCamera::Impl {
  std::shared_ptr<lc::Camera> camera;
  std::unique_ptr<lc::CameraConfiguration> config;
  std::unique_ptr<lc::FrameBufferAllocator> allocator;
  std::vector<std::unique_ptr<lc::Request>> requests;
  std::vector<const std::uint8_t*> maps;  // plane 0 of each request's buffer
  std::vector<std::size_t> map_lengths;
  std::vector<void*> map_bases;
  std::vector<std::vector<std::uint8_t>> yuyv_luma;
  lc::Stream* stream = nullptr;
  RequestRing ring;
  int event_fd = -1;
  std::atomic<bool> disconnected{false};
  std::atomic<unsigned> overflow{0};
  bool acquired = false, started = false;
  int width = 0, height = 0, stride = 0;
  PixelFormat format = PixelFormat::kUnknown;
  std::uint64_t sequence = 0;

  // libcamera's thread: never blocks (ring push + one eventfd write).
  void onCompleted(lc::Request* r) {
    if (r->status() == lc::Request::RequestCancelled) return;
    if (!ring.push(r)) {
      overflow.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    const std::uint64_t one = 1;
    (void)!::write(event_fd, &one, sizeof(one));
  }
  void onDisconnected() {
    disconnected.store(true);
    const std::uint64_t one = 1;
    (void)!::write(event_fd, &one, sizeof(one));
  }

  int configure(const CameraConfig& c);
  int allocate();
  void teardown();
};

int LibcameraCamera::Impl::configure(const CameraConfig& c) {
  config = camera->generateConfiguration({lc::StreamRole::Viewfinder});
  if (!config || config->empty()) return -EINVAL;
  lc::StreamConfiguration& sc = config->at(0);
  sc.size = lc::Size(static_cast<unsigned>(c.width), static_cast<unsigned>(c.height));
  sc.bufferCount = static_cast<unsigned>(c.buffers < 2 ? 2 : c.buffers);
  // The preferred format if the pipeline has it, otherwise any luma format it lists.
  const PixelFormat order[] = {c.format, PixelFormat::kGrey, PixelFormat::kNv12, PixelFormat::kYu12, PixelFormat::kYuyv};
  const std::vector<lc::PixelFormat> offered = sc.formats().pixelformats();
  sc.pixelFormat = lc::PixelFormat();
  for (PixelFormat f : order) {
    for (const lc::PixelFormat& o : offered) {
      if (sc.pixelFormat.isValid()) break;
      if (f != PixelFormat::kUnknown && o == toLibcamera(f)) sc.pixelFormat = o;
    }
  }
  if (!sc.pixelFormat.isValid()) return -ENOTSUP;
  if (config->validate() == lc::CameraConfiguration::Invalid) return -EINVAL;
  format = fromLibcamera(sc.pixelFormat);  // validate() may have adjusted it
  if (format == PixelFormat::kUnknown) return -ENOTSUP;
  if (const int r = camera->configure(config.get()); r < 0) return r;
  width = static_cast<int>(sc.size.width);
  height = static_cast<int>(sc.size.height);
  stride = static_cast<int>(sc.stride) > 0 ? static_cast<int>(sc.stride) : minBytesPerLine(format, width);
  stream = sc.stream();
  return 0;
}

int LibcameraCamera::Impl::allocate() {
  allocator = std::make_unique<lc::FrameBufferAllocator>(camera);
  if (allocator->allocate(stream) < 0) return -ENOMEM;
  for (const std::unique_ptr<lc::FrameBuffer>& b : allocator->buffers(stream)) {
    const lc::FrameBuffer::Plane& p = b->planes()[0];
    const std::size_t len = p.offset + p.length;  // map from 0: offsets need not be page aligned
    void* base = ::mmap(nullptr, len, PROT_READ, MAP_SHARED, p.fd.get(), 0);
    if (base == MAP_FAILED) return -errno;
    map_bases.push_back(base);
    map_lengths.push_back(len);
    maps.push_back(static_cast<const std::uint8_t*>(base) + p.offset);
    if (format == PixelFormat::kYuyv) yuyv_luma.emplace_back(std::size_t(width) * std::size_t(height));
    std::unique_ptr<lc::Request> req = camera->createRequest(requests.size());
    if (!req) return -ENOMEM;
    if (const int r = req->addBuffer(stream, b.get()); r < 0) return r;
    requests.push_back(std::move(req));
  }
  return 0;
}

void LibcameraCamera::Impl::teardown() {
  if (camera) {
    if (started) camera->stop();
    camera->requestCompleted.disconnect(this);
    camera->disconnected.disconnect(this);
  }
  started = false;
  requests.clear();
  for (std::size_t i = 0; i < map_bases.size(); ++i) ::munmap(map_bases[i], map_lengths[i]);
  map_bases.clear(), map_lengths.clear(), maps.clear(), yuyv_luma.clear();
  allocator.reset();
  config.reset();
  if (camera && acquired) camera->release();
  acquired = false;
  camera.reset();
  if (event_fd >= 0) ::close(event_fd);
  event_fd = -1;
  while (ring.pop() != nullptr) {
  }
}

LibcameraCamera::LibcameraCamera(std::string id) : id_(std::move(id)), impl_(std::make_unique<Impl>()) {}
LibcameraCamera::~LibcameraCamera() { close(); }
bool LibcameraCamera::isOpen() const { return impl_->started; }
int LibcameraCamera::width() const { return impl_->width; }
int LibcameraCamera::height() const { return impl_->height; }
PixelFormat LibcameraCamera::format() const { return impl_->format; }
void LibcameraCamera::close() { impl_->teardown(); }

int LibcameraCamera::listCameras(std::string* ids) {
  int err = 0;
  lc::CameraManager* cm = manager(&err);
  if (!cm) return err < 0 ? err : -ENODEV;
  ids->clear();
  for (const std::shared_ptr<lc::Camera>& c : cm->cameras()) *ids += c->id() + "\n";
  return static_cast<int>(cm->cameras().size());
}

int LibcameraCamera::open(const CameraConfig& config) {
  close();
  int err = 0;
  lc::CameraManager* cm = manager(&err);
  if (!cm) return err < 0 ? err : -ENODEV;
  Impl& m = *impl_;
  const std::vector<std::shared_ptr<lc::Camera>> cams = cm->cameras();
  char* end = nullptr;
  const long index = id_.empty() ? 0 : std::strtol(id_.c_str(), &end, 10);  // NOLINT: strtol's type
  if (id_.empty() || (end && *end == '\0')) {
    if (index >= 0 && std::size_t(index) < cams.size()) m.camera = cams[std::size_t(index)];
  } else {
    m.camera = cm->get(id_);
  }
  if (!m.camera) return -ENODEV;
  m.event_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (m.event_fd < 0) return -errno;
  int r = m.camera->acquire();
  m.acquired = r == 0;
  if (r == 0) r = m.configure(config);
  if (r == 0) r = m.allocate();
  if (r == 0) {
    m.camera->requestCompleted.connect(&m, &Impl::onCompleted);
    m.camera->disconnected.connect(&m, &Impl::onDisconnected);
    r = m.camera->start();
    m.started = r == 0;
  }
  for (std::size_t i = 0; r == 0 && i < m.requests.size(); ++i) r = m.camera->queueRequest(m.requests[i].get());
  if (r < 0) close();
  m.sequence = 0;
  return r;
}

int LibcameraCamera::acquire(int timeout_ms, CameraFrame* out) {
  Impl& m = *impl_;
  if (!m.started) return -EBADF;
  lc::Request* req = m.ring.pop();
  if (req == nullptr) {
    if (m.disconnected.load()) return -ENODEV;
    pollfd p{m.event_fd, POLLIN, 0};
    const int w = ::poll(&p, 1, timeout_ms);
    if (w < 0) return errno == EINTR ? 0 : -errno;
    std::uint64_t n = 0;
    (void)!::read(m.event_fd, &n, sizeof(n));
    if (m.disconnected.load()) return -ENODEV;
    req = m.ring.pop();
    if (req == nullptr) return 0;
  }
  const std::size_t slot = static_cast<std::size_t>(req->cookie());
  const lc::FrameBuffer* buffer = req->findBuffer(m.stream);
  const lc::FrameMetadata& md = buffer->metadata();
  int r = 0;
  if (m.format == PixelFormat::kYuyv) {
    ImageU8 dst(m.yuyv_luma[slot].data(), m.width, m.height);
    r = extractYuyvLuma(m.maps[slot], m.map_lengths[slot], m.width, m.height, m.stride, dst);
    out->luma = dst;
  } else {
    r = lumaView(m.format, m.maps[slot], m.map_lengths[slot], m.width, m.height, m.stride, &out->luma);
  }
  out->t_capture_ns = static_cast<std::int64_t>(md.timestamp);
  out->sequence = m.sequence++;
  out->slot = static_cast<int>(slot);
  if (r < 0 || md.status != lc::FrameMetadata::FrameSuccess) {
    (void)release(*out);
    return r < 0 ? r : 0;
  }
  return 1;
}

int LibcameraCamera::release(const CameraFrame& frame) {
  Impl& m = *impl_;
  if (!m.started) return -EBADF;
  if (frame.slot < 0 || std::size_t(frame.slot) >= m.requests.size()) return -EINVAL;
  lc::Request* req = m.requests[std::size_t(frame.slot)].get();
  req->reuse(lc::Request::ReuseBuffers);
  return m.camera->queueRequest(req);
}

#else  // no libcamera at build time

struct LibcameraCamera::Impl {};
LibcameraCamera::LibcameraCamera(std::string id) : id_(std::move(id)) {}
LibcameraCamera::~LibcameraCamera() = default;
bool LibcameraCamera::isOpen() const { return false; }
int LibcameraCamera::width() const { return 0; }
int LibcameraCamera::height() const { return 0; }
PixelFormat LibcameraCamera::format() const { return PixelFormat::kUnknown; }
void LibcameraCamera::close() {}
int LibcameraCamera::listCameras(std::string* ids) {
  ids->clear();
  return -ENOTSUP;
}
int LibcameraCamera::open(const CameraConfig&) { return -ENOTSUP; }
int LibcameraCamera::acquire(int, CameraFrame*) { return -ENOTSUP; }
int LibcameraCamera::release(const CameraFrame&) { return -ENOTSUP; }

#endif

}  // namespace mapfix::hal
