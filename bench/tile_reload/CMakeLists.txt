# Tile reloads (io::TileReloader, docs/LOCALIZATION.md section 3): an estimate walked across a tile
# set; the start-up check and sizing, then per reload its time and heap allocations.
add_executable(mapfix-bench-tile-reload main.cpp startup.cpp synthetic_tiles.cpp ${PROJECT_SOURCE_DIR}/apps/track/alloc_count.cpp)
target_include_directories(mapfix-bench-tile-reload PRIVATE ${PROJECT_SOURCE_DIR}/apps/track)
target_link_libraries(mapfix-bench-tile-reload PRIVATE mapfix_io mapfix::core mapfix_warnings)
