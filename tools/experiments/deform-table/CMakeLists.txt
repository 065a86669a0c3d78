# The deformation table of Figs. 2.14–2.16 (README.md).
add_executable(deform-table deform_table.cpp)
target_link_libraries(deform-table PRIVATE fires_geometry fires_args nlohmann_json::nlohmann_json)
