# Test support (tests/support, a library by the layout rule): fires_test_support (paths, temporary
# directories, files) for every test, fires_test_process (children, the launcher's output) for
# those that start processes, and the doctest main. fires_doctest links fires_test_main, and
# fires_test_process when a source includes fires/test/process.hpp (tools/cmake/fires.cmake).
add_library(fires_test_support STATIC support/src/support.cpp)
target_include_directories(fires_test_support PUBLIC support/include)
target_link_libraries(fires_test_support PUBLIC nlohmann_json::nlohmann_json)
target_compile_definitions(fires_test_support PRIVATE
  FIRES_DEFAULT_BIN_DIR="${CMAKE_BINARY_DIR}/bin" FIRES_DEFAULT_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FIRES_DEFAULT_SHARED_DIR="${FIRES_SHARED_DIR}")

add_library(fires_test_process STATIC support/src/process.cpp)
target_link_libraries(fires_test_process PUBLIC fires_test_support fires_launch)

add_library(fires_test_main STATIC support/src/test_main.cpp)
target_link_libraries(fires_test_main PUBLIC doctest::doctest fires_test_support nlohmann_json::nlohmann_json)

fires_add_subdirectories(tests)

# Repository checks (no build product needed): the include layering of docs/architecture.md §3 on
# the tree, and the check itself on a temporary copy with deliberately broken includes.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME test_layering COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tools/check-layering.py
                                    --root ${CMAKE_SOURCE_DIR})
add_test(NAME test_check_layering COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/tools/tests/test_check_layering.py
                                          --root ${CMAKE_SOURCE_DIR})
set_tests_properties(test_layering test_check_layering PROPERTIES TIMEOUT 120 LABELS no-sanitize)

# A node executable links neither SQLite nor the launcher; the check is shown to fail on `fires`,
# which links both.
if(TARGET fires-triangulator)
  add_test(NAME test_node_links_no_sqlite COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:fires-triangulator>
                                                  -P ${CMAKE_SOURCE_DIR}/tools/cmake/check_not_linked.cmake)
endif()
add_test(NAME test_node_links_check_fails_on_fires COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:fires>
                                                           -P ${CMAKE_SOURCE_DIR}/tools/cmake/check_not_linked.cmake)
set_tests_properties(test_node_links_check_fails_on_fires PROPERTIES PASS_REGULAR_EXPRESSION "links SQLite")
