# Pen integration tests: the real simulator, the real driver node, a real pty.
add_library(fires_pen_test_harness STATIC pen_harness.cpp)
target_link_libraries(fires_pen_test_harness PUBLIC fires_test_main fires_test_process fires_runtime fires_graph_file fires_launch nlohmann_json::nlohmann_json)

fires_doctest(test_pen_link SOURCES test_pen_link.cpp LIBS fires_pen_test_harness fires_pen_driver TIMEOUT 120 LABELS pen)
add_dependencies(test_pen_link fires-pen-sim fires-pen-driver)
foreach(t pen_sim_states pen_errors pen_graph)
  fires_doctest(test_${t} SOURCES test_${t}.cpp LIBS fires_pen_test_harness fires_motion TIMEOUT 120 LABELS pen)
  add_dependencies(test_${t} fires-pen-sim fires-pen-driver fires)
endforeach()

# libFuzzer target for the decoder and a 25 s fuzz run as a test, when clang with libFuzzer is
# available (tools/setup.sh installs clang and libclang-rt-14-dev). The fuzzer carries its own
# ASan+UBSan, so the sanitizer pass of tools/run-tests.sh skips it (label no-sanitize).
find_program(FIRES_CLANGXX NAMES clang++ clang++-14)
set(FIRES_LIBFUZZER OFF)
if(FIRES_CLANGXX)
  set(probe ${CMAKE_BINARY_DIR}/libfuzzer_probe)
  file(WRITE ${probe}.cpp "#include <cstdint>\n#include <cstddef>\nextern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${FIRES_CLANGXX} -fsanitize=fuzzer,address ${probe}.cpp -o ${probe}
                  RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(FIRES_LIBFUZZER ON)
  endif()
endif()
if(FIRES_LIBFUZZER)
  set(fuzz_dir ${CMAKE_BINARY_DIR}/bin/fuzz)
  set(fuzz_bin ${fuzz_dir}/fuzz_pen_parser)
  set(parser_dir ${CMAKE_SOURCE_DIR}/nodes/pen_driver)
  add_custom_command(OUTPUT ${fuzz_bin}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${fuzz_dir}
    COMMAND ${FIRES_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
            -I${parser_dir}/include ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_pen_parser.cpp ${parser_dir}/src/packet_parser.cpp
            -o ${fuzz_bin}
    DEPENDS fuzz/fuzz_pen_parser.cpp ${parser_dir}/src/packet_parser.cpp ${parser_dir}/include/fires/pen_driver/packet_parser.hpp
    COMMENT "clang: libFuzzer target fuzz_pen_parser"
    VERBATIM)
  add_custom_target(fuzz_pen_parser ALL DEPENDS ${fuzz_bin})
  add_test(NAME fuzz_pen_parser
           COMMAND sh -c "rm -rf \"$1\" && mkdir -p \"$1\" && exec \"$0\" -max_total_time=25 -timeout=10 -rss_limit_mb=2048 -dict=\"$2\" -print_final_stats=1 \"$1\""
                   ${fuzz_bin} ${CMAKE_BINARY_DIR}/fuzz_pen_parser_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/pen.dict)
  set_tests_properties(fuzz_pen_parser PROPERTIES TIMEOUT 90 LABELS "pen;fuzz;no-sanitize")
  message(STATUS "libFuzzer available: fuzz_pen_parser runs 25 s in ctest")
else()
  message(STATUS "clang with libFuzzer not found: the pen parser fuzz run is skipped")
endif()
