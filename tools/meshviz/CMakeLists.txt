# meshviz: the App. A viewer (window, or headless snapshots and picks). Everything but main.cpp
# is an object library, so the benchmark and the tests run the same App and panels; the Model
# tab's panels are the panel_*.cpp files found here (each registers itself with MESHVIZ_PANEL).
file(GLOB meshviz_panels CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/panel_*.cpp)
add_library(meshviz_core OBJECT app.cpp cli.cpp document.cpp headless.cpp jobs.cpp log.cpp panel.cpp ui.cpp
                                widgets.cpp ${meshviz_panels})
target_include_directories(meshviz_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshviz_core PUBLIC fires_render fires_geometry fires_args nlohmann_json::nlohmann_json)
add_executable(meshviz main.cpp)
target_link_libraries(meshviz PRIVATE meshviz_core)
add_subdirectory(tests)
