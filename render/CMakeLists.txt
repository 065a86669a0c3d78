# fires_render: OpenGL 3.3 core drawing of meshes, polylines, points and camera frames, the App. A
# render modes, colour maps, camera, picking and PNG screenshots (docs/rendering.md). Contexts:
# headless through EGL (Mesa's surfaceless platform, no display needed) or a GLFW window; panels
# and overlay text through Dear ImGui. No ZeroMQ: a node feeds it through live_scene.hpp.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 REQUIRED)
find_package(PNG REQUIRED)  # snapshots: a fast zlib level, which stb's writer does not offer
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)

file(GLOB_RECURSE render_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fires_render STATIC ${render_sources})
target_include_directories(fires_render PUBLIC include)
# libimgui.a holds the GLFW and OpenGL3 backends, so glfw comes after it; the OpenGL3 backend
# loads its entry points with dlopen.
target_link_libraries(fires_render PUBLIC fires_geometry Eigen3::Eigen PkgConfig::IMGUI glfw OpenGL::OpenGL OpenGL::EGL
                                          Threads::Threads PNG::PNG ${CMAKE_DL_LIBS} nlohmann_json::nlohmann_json)

# Tests that draw start their GL context themselves (EGL needs no display); under ASan they read
# the driver-only LeakSanitizer suppressions next to this file.
set(FIRES_RENDER_LSAN_SUPPRESSIONS ${CMAKE_CURRENT_SOURCE_DIR}/tests/lsan-mesa.supp CACHE INTERNAL "")
add_subdirectory(tests)
