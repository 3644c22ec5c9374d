# mapfix::io: file formats for the apps and tests (may allocate; never used on the frame path).
mapfix_add_layer(io)
target_link_libraries(mapfix_io PUBLIC mapfix::core)
find_package(PNG REQUIRED)
target_link_libraries(mapfix_io PRIVATE PNG::PNG)
# io::TileLoader's thread (tile reloads off the frame loop).
find_package(Threads REQUIRED)
target_link_libraries(mapfix_io PUBLIC Threads::Threads)
