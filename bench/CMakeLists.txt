# bench/: latency and allocation benchmarks against ViSP and OpenCV.
