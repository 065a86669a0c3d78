# Shared doctest main and test support, then the project-level test folders.
add_library(fires_test_main STATIC support/test_main.cpp support/test_support.cpp)
target_include_directories(fires_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(fires_test_main PRIVATE
  FIRES_DEFAULT_BIN_DIR="${CMAKE_BINARY_DIR}/bin" FIRES_DEFAULT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FIRES_DEFAULT_SHARED_DIR="${FIRES_SHARED_DIR}")
target_link_libraries(fires_test_main PUBLIC doctest::doctest fires_runtime fires_launch nlohmann_json::nlohmann_json)

fires_add_subdirectories(tests)
