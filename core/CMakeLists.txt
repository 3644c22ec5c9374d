# core: pure algorithms. No OS headers, no threads, no I/O, no heap after init(). Eigen only.
mapfix_add_layer(core)
target_link_libraries(mapfix_core PUBLIC Eigen3::Eigen)
# Exceptions stay on so Eigen and user code link normally, but core never throws: the frame path
# reports errors with Status / Result (see docs/ARCHITECTURE.md).
