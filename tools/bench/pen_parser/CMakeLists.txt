# Pen stream decoder throughput against the link rate (run.sh records from fires-pen-sim first).
add_executable(fires-bench-pen-parser pen_parser_bench.cpp)
target_link_libraries(fires-bench-pen-parser PRIVATE fires_pen_driver fires_pen_device fires_args)
