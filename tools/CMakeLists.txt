find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

# Pipeline runners and report helpers shared by the tools.
add_library(diskify_tools_common STATIC common.cpp gallery.cpp plot_svg.cpp plot_png.cpp)
target_link_libraries(diskify_tools_common PUBLIC diskify::diskify nlohmann_json::nlohmann_json
  CLI11::CLI11 ${DISKIFY_STB_LIBRARY})
target_include_directories(diskify_tools_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
diskify_set_warnings(diskify_tools_common)

add_executable(diskify-segment segment.cpp)
add_executable(diskify-cut cut.cpp)
add_executable(diskify-bench bench.cpp)
add_executable(diskify-eval eval.cpp)
add_executable(diskify-batch batch.cpp)
add_executable(diskify-plot plot.cpp)
foreach(tool diskify-segment diskify-cut diskify-bench diskify-eval diskify-batch diskify-plot)
  target_link_libraries(${tool} PRIVATE diskify_tools_common CLI11::CLI11)
  diskify_set_warnings(${tool})
  install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
