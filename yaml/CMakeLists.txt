# fires_yaml: header-only helper for readers of hand-written YAML files (rigs, scenes, motion
# scripts): errors as "FILE:LINE: what". Below the runtime, so vision and motion can use it.
add_library(fires_yaml INTERFACE)
target_include_directories(fires_yaml INTERFACE include)
target_link_libraries(fires_yaml INTERFACE yaml-cpp)
