# fires_args: header-only; CLI11 under the command-line contract (docs/architecture.md §5).
add_library(fires_args INTERFACE)
target_include_directories(fires_args INTERFACE include)
target_link_libraries(fires_args INTERFACE CLI11::CLI11)
