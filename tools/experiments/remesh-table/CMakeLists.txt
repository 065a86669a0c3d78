# remesh-table: Table 2.3 (AR vs LF, regularization only) on fandisk and igea.
add_executable(remesh-table remesh_table.cpp)
target_link_libraries(remesh-table PRIVATE fires_geometry nlohmann_json::nlohmann_json)
