# reconstructor (thesis Fig. 3.2, §6): the stage fires_reconstructor (Params, Reconstructor over
# geometry's reconstruction, LatestOnlyWorker) and the node fires-reconstructor.
add_library(fires_reconstructor STATIC src/reconstructor.cpp)
target_include_directories(fires_reconstructor PUBLIC include)
target_link_libraries(fires_reconstructor PUBLIC fires_mesh_codec Threads::Threads)

fires_doctest(test_reconstructor SOURCES tests/test_reconstructor.cpp LIBS fires_reconstructor TIMEOUT 120)

add_executable(fires-reconstructor reconstructor_main.cpp)
target_link_libraries(fires-reconstructor PRIVATE fires_runtime fires_graph_file fires_reconstructor)
