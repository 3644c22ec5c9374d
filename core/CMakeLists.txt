# core: pure algorithms. No OS headers, no threads, no I/O, no heap after init(). Eigen only.
mapfix_add_layer(core)
target_link_libraries(mapfix_core PUBLIC Eigen3::Eigen)
# Exceptions stay on so Eigen and user code link normally, but core never throws: the frame path
# reports errors with Status / Result (see docs/ARCHITECTURE.md).
# Same bytes in, same features out on x86-64, aarch64 and armhf: GCC would otherwise contract
# a * b + c into FMA on ARM (not on x86-64 without -mfma), changing the last bits of the
# per-segment fits and of the rasterizer.
target_compile_options(mapfix_core PRIVATE -ffp-contract=off)
