# A downstream project: checks that find_package(Diskify) works after cmake --install (.ci/run).
cmake_minimum_required(VERSION 3.18)
project(consumer CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Diskify REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE diskify::diskify)
