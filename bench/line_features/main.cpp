// mapfix-bench-line-features: the complete line-feature extraction (edges -> segments -> corners ->
// Vertical/Horizontal Line Features) against cv::Canny alone, cv::ximgproc::FastLineDetector and
// cv::LineSegmentDetector on the same frames in the same run, one thread, medians over repeated
// runs (methods interleaved run by run, so machine load hits all alike); then the repeatability of
// the segments between consecutive cube frames; optionally the docs pictures.
//
//   mapfix-bench-line-features [--runs N] [--pairs N] [--data DIR] [--pictures DIR] [--json FILE]
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/ximgproc/fast_line_detector.hpp>
#include <string>
#include <vector>

#include "mapfix/bench/report.hpp"
#include "mapfix/image/line_features.hpp"

namespace {

using mapfix::LineFeatureExtractor;

struct Seg {
  double x0, y0, x1, y1;
  double length() const { return std::hypot(x1 - x0, y1 - y0); }
};

using mapfix::bench::threadMs;
using mapfix::bench::wallMs;
double median(const std::vector<double>& v) { return mapfix::bench::percentile(v, 0.5); }

// Owns the arena block and the extractor for one frame size.
struct Ours {
  std::vector<std::uint8_t> memory;
  mapfix::Arena arena;
  LineFeatureExtractor extractor;
  explicit Ours(int w, int h) : memory(LineFeatureExtractor::requiredBytes(mapfix::LineFeatureConfig(), w, h)) {
    arena = mapfix::Arena(memory.data(), memory.size());
    if (!mapfix::ok(extractor.init(mapfix::LineFeatureConfig(), w, h, arena))) std::fprintf(stderr, "init failed\n");
  }
  void run(const cv::Mat& img) {
    const mapfix::ConstImageU8 view(img.data, img.cols, img.rows, std::ptrdiff_t(img.step));
    (void)extractor.extract(view);
  }
  std::vector<Seg> segments() const {
    std::vector<Seg> out;
    for (const mapfix::LineSegment& s : extractor.segments()) out.push_back({s.p0.x(), s.p0.y(), s.p1.x(), s.p1.y()});
    return out;
  }
};

std::vector<Seg> toSegs(const std::vector<cv::Vec4f>& lines) {
  std::vector<Seg> out;
  for (const cv::Vec4f& l : lines) out.push_back({l[0], l[1], l[2], l[3]});
  return out;
}

struct Methods {
  Ours ours;
  cv::Ptr<cv::ximgproc::FastLineDetector> fld = cv::ximgproc::createFastLineDetector();
  cv::Ptr<cv::LineSegmentDetector> lsd = cv::createLineSegmentDetector(cv::LSD_REFINE_STD);
  cv::Mat canny_out;
  std::vector<cv::Vec4f> lines;
  explicit Methods(int w, int h) : ours(w, h) {}
  // The same thresholds as ours (Sobel units, L1), Sobel aperture 3.
  void canny(const cv::Mat& img) {
    const mapfix::CannyConfig c;
    cv::Canny(img, canny_out, c.low_threshold, c.high_threshold, 3, false);
  }
  std::vector<Seg> runFld(const cv::Mat& img) {
    fld->detect(img, lines);
    return toSegs(lines);
  }
  std::vector<Seg> runLsd(const cv::Mat& img) {
    lsd->detect(img, lines);
    return toSegs(lines);
  }
};

void timeOnce(const std::function<void()>& f, std::vector<double>* cpu, std::vector<double>* wall) {
  const double c0 = threadMs(), w0 = wallMs();
  f();
  cpu->push_back(threadMs() - c0);
  wall->push_back(wallMs() - w0);
}

// JSON rows of one frame: ours against Canny (the issue-9 target), FLD and LSD against ours.
void reportFrame(const std::string& key, const std::string& name, const std::vector<double> (&cpu)[4],
                 mapfix::bench::Report* report) {
  using mapfix::bench::summarize;
  const std::string group = "line features, " + name;
  report->add(key + "/mapfix", group, "mapfix complete extraction", "ms", summarize(cpu[0]))
      .ratioTo(key + "/opencv_canny")
      .target("ratio", "<=", 1.0);
  report->add(key + "/opencv_canny", group, "cv::Canny alone", "ms", summarize(cpu[1]));
  report->add(key + "/opencv_fld", group, "cv::ximgproc::FastLineDetector", "ms", summarize(cpu[2]))
      .ratioTo(key + "/mapfix");
  report->add(key + "/opencv_lsd", group, "cv::LineSegmentDetector", "ms", summarize(cpu[3])).ratioTo(key + "/mapfix");
}

void benchFrame(const std::string& key, const std::string& name, const cv::Mat& img, int runs,
                mapfix::bench::Report* report) {
  Methods m(img.cols, img.rows);
  std::vector<double> cpu[4], wall[4];
  const std::function<void()> fs[4] = {[&] { m.ours.run(img); }, [&] { m.canny(img); }, [&] { m.runFld(img); },
                                       [&] { m.runLsd(img); }};
  for (int r = 0; r < runs + 3; ++r)
    for (int k = 0; k < 4; ++k) {
      if (r < 3) fs[k]();  // warm-up
      else timeOnce(fs[k], &cpu[k], &wall[k]);
    }
  const double ours = median(cpu[0]);
  std::printf("| %s | %.3f (%.3f) | %.3f (%.3f) | %.3f (%.3f) | %.3f (%.3f) | %.2f | %.1fx | %.1fx | %zu / %zu / %zu |\n",
              name.c_str(), ours, median(wall[0]), median(cpu[1]), median(wall[1]), median(cpu[2]), median(wall[2]),
              median(cpu[3]), median(wall[3]), ours / median(cpu[1]), median(cpu[2]) / ours, median(cpu[3]) / ours,
              m.ours.extractor.segments().size(), m.ours.extractor.corners().size(), m.ours.extractor.features().size());
  reportFrame(key, name, cpu, report);
}

double angleDeg(const Seg& s) { return std::atan2(s.y1 - s.y0, s.x1 - s.x0) * 180.0 / M_PI; }

// s has a counterpart in `others`: within 3 deg, both ends within 3 px of its line, overlapping.
bool hasMatch(const Seg& s, const std::vector<Seg>& others) {
  for (const Seg& o : others) {
    if (o.length() < 10.0) continue;
    double da = std::fabs(angleDeg(s) - angleDeg(o));
    da = std::fmod(da, 180.0);
    if (std::min(da, 180.0 - da) > 3.0) continue;
    const double len = o.length(), ux = (o.x1 - o.x0) / len, uy = (o.y1 - o.y0) / len;
    auto normal = [&](double x, double y) { return std::fabs((x - o.x0) * uy - (y - o.y0) * ux); };
    auto along = [&](double x, double y) { return (x - o.x0) * ux + (y - o.y0) * uy; };
    if (normal(s.x0, s.y0) > 3.0 || normal(s.x1, s.y1) > 3.0) continue;
    const double a0 = std::min(along(s.x0, s.y0), along(s.x1, s.y1)), a1 = std::max(along(s.x0, s.y0), along(s.x1, s.y1));
    const double overlap = std::min(a1, len) - std::max(a0, 0.0);
    if (overlap >= 0.5 * std::min(a1 - a0, len)) return true;
  }
  return false;
}

void repeatability(const std::string& data, int pairs, mapfix::bench::Report* report) {
  const int kMinLength = 20;
  Methods m(640, 480);
  double rep[3] = {0, 0, 0}, count[3] = {0, 0, 0};
  std::vector<Seg> prev[3];
  int used = 0;
  for (int i = 0; i <= pairs; ++i) {
    char path[64];
    std::snprintf(path, sizeof path, "/mbt/cube/image%04d.pgm", i);
    const cv::Mat img = cv::imread(data + path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) break;
    m.ours.run(img);
    std::vector<Seg> cur[3] = {m.ours.segments(), m.runFld(img), m.runLsd(img)};
    for (int k = 0; k < 3; ++k) {
      std::vector<Seg> longer;
      for (const Seg& s : cur[k])
        if (s.length() >= kMinLength) longer.push_back(s);
      if (i > 0 && !prev[k].empty()) {
        int matched = 0;
        for (const Seg& s : prev[k]) matched += hasMatch(s, cur[k]);
        rep[k] += double(matched) / prev[k].size();
        count[k] += double(prev[k].size());
      }
      prev[k] = longer;
    }
    if (i > 0) ++used;
  }
  if (used == 0) return;
  std::printf("\nRepeatability, cube frames 0..%d (%d consecutive pairs): share of segments >= %d px in frame t that\n"
              "reappear in frame t+1 (within 3 deg, both ends within 3 px of the line, half overlapping)\n\n",
              used, used, kMinLength);
  std::printf("| method | repeatability | segments >= %d px per frame |\n|---|---|---|\n", kMinLength);
  const char* names[3] = {"mapfix (ours)", "FastLineDetector", "LSD"};
  const char* keys[3] = {"mapfix", "opencv_fld", "opencv_lsd"};
  for (int k = 0; k < 3; ++k) {
    std::printf("| %s | %.1f %% | %.0f |\n", names[k], 100.0 * rep[k] / used, count[k] / used);
    report->addValue(std::string("repeatability/") + keys[k], "segment repeatability, cube frames (higher is better)",
                     names[k], "%", 100.0 * rep[k] / used);
  }
}

// ---- pictures ---------------------------------------------------------------------------------

struct Rgb {
  int w, h;
  std::vector<std::uint8_t> px;
  void put(int x, int y, const std::uint8_t c[3]) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    std::memcpy(&px[(std::size_t(y) * w + x) * 3], c, 3);
  }
  void line(Eigen::Vector2d a, Eigen::Vector2d b, const std::uint8_t c[3], int thick) {
    const int n = int((b - a).norm()) * 2 + 1;
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector2d p = a + (b - a) * (double(i) / n);
      for (int dy = 0; dy < thick; ++dy)
        for (int dx = 0; dx < thick; ++dx) put(int(std::lround(p.x())) + dx, int(std::lround(p.y())) + dy, c);
    }
  }
};

bool writePng(const std::string& path, const Rgb& img) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return false;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, png_uint_32(img.w), png_uint_32(img.h), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 9);
  png_write_info(png, info);
  for (int y = 0; y < img.h; ++y) png_write_row(png, const_cast<png_bytep>(&img.px[std::size_t(y) * img.w * 3]));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(f);
  return true;
}

void picture(const cv::Mat& img, const std::string& path) {
  Ours o(img.cols, img.rows);
  o.run(img);
  Rgb rgb{img.cols, img.rows, std::vector<std::uint8_t>(std::size_t(img.cols) * img.rows * 3)};
  const auto& edges = o.extractor.edges();
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const bool e = (edges.edgeMap().at(x, y) & mapfix::edge_code::kMask) == mapfix::edge_code::kEdge;
      const std::uint8_t v = e ? 150 : std::uint8_t(img.at<std::uint8_t>(y, x) / 3);
      const std::uint8_t c[3] = {v, v, v};
      rgb.put(x, y, c);
    }
  const std::uint8_t cyan[3] = {0, 200, 255}, red[3] = {255, 40, 40}, green[3] = {40, 255, 40},
                     blue[3] = {80, 120, 255}, yellow[3] = {255, 230, 0};
  for (const mapfix::LineSegment& s : o.extractor.segments()) rgb.line(s.p0, s.p1, cyan, 1);
  for (const mapfix::LineFeature& f : o.extractor.features()) {
    const std::uint8_t* c = f.kind == mapfix::LineFeatureKind::kLeftVertical    ? red
                            : f.kind == mapfix::LineFeatureKind::kRightVertical ? green
                            : f.kind == mapfix::LineFeatureKind::kTopHorizontal ? blue
                                                                                : yellow;
    rgb.line(f.p0, f.p1, c, 2);
  }
  const std::uint8_t corner_colors[4][3] = {{255, 0, 0}, {255, 160, 0}, {0, 255, 0}, {255, 0, 255}};
  for (const mapfix::Corner& c : o.extractor.corners()) {
    const std::uint8_t* col = corner_colors[int(c.type)];
    rgb.line(c.point, c.point + 7.0 * c.arm[0], col, 2);
    rgb.line(c.point, c.point + 7.0 * c.arm[1], col, 2);
  }
  std::printf("%s: %s (%zu segments, %zu corners, %zu features)\n", writePng(path, rgb) ? "wrote" : "FAILED to write",
              path.c_str(), o.extractor.segments().size(), o.extractor.corners().size(), o.extractor.features().size());
}

}  // namespace

int main(int argc, char** argv) {
  mapfix::bench::Report report("line_features", argc, argv);
  std::string json;
  mapfix::bench::takeJsonFlag(&argc, argv, &json);
  int runs = 101, pairs = 20;
  std::string data = MAPFIX_VISP_DATA, pictures;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--runs") runs = std::atoi(argv[i + 1]);
    else if (a == "--pairs") pairs = std::atoi(argv[i + 1]);
    else if (a == "--data") data = argv[i + 1];
    else if (a == "--pictures") pictures = argv[i + 1];
  }
  cv::setNumThreads(1);
  struct Frame {
    const char *key, *name, *path;
  };
  const Frame frames[3] = {{"castle", "Castle-simu Image_0001", "/mbt-depth/Castle-simu/Images/Image_0001.pgm"},
                           {"cube", "cube image0000", "/mbt/cube/image0000.pgm"},
                           {"castel", "castel image_0000", "/mbt-depth/castel/castel/image_0000.pgm"}};
  std::printf("%s\n\n", mapfix::bench::describe(report.machine()).c_str());
  std::printf("Per-frame time, ms, median of %d runs: thread CPU time (wall clock in brackets); one thread\n"
              "(cv::setNumThreads(1)); cv::Canny with the same thresholds as ours (%d, %d, L1, aperture 3).\n\n",
              runs, mapfix::CannyConfig().low_threshold, mapfix::CannyConfig().high_threshold);
  std::printf("| frame | ours: complete extraction | cv::Canny alone | FastLineDetector | LSD | ours / Canny | FLD / ours "
              "| LSD / ours | ours: segments / corners / features |\n|---|---|---|---|---|---|---|---|---|\n");
  for (const Frame& f : frames) {
    const cv::Mat img = cv::imread(data + f.path, cv::IMREAD_GRAYSCALE);
    if (img.empty()) {
      std::printf("| %s | missing: %s%s |\n", f.name, data.c_str(), f.path);
      report.note(std::string("missing frame: ") + data + f.path);
      continue;
    }
    benchFrame(f.key, f.name, img, runs, &report);
  }
  repeatability(data, pairs, &report);
  if (!pictures.empty()) {
    std::printf("\n");
    picture(cv::imread(data + "/mbt/cube/image0000.pgm", cv::IMREAD_GRAYSCALE), pictures + "/features_cube.png");
    picture(cv::imread(data + "/mbt-depth/Castle-simu/Images/Image_0001.pgm", cv::IMREAD_GRAYSCALE),
            pictures + "/features_castle.png");
  }
  report.note("thread CPU time per frame, median of " + std::to_string(runs) +
              " runs interleaved method by method; one thread (cv::setNumThreads(1)); cv::Canny with our thresholds");
  std::string error;
  if (!json.empty() && !report.write(json, &error)) {
    std::fprintf(stderr, "mapfix-bench-line-features: %s\n", error.c_str());
    return 1;
  }
  return 0;
}
