# A separate project that uses an installed mapfix through find_package(mapfix): proves the
# install tree and the exported targets work for firmware projects that vendor mapfix as a package.
cmake_minimum_required(VERSION 3.20)
project(mapfix_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(mapfix REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mapfix::core)
