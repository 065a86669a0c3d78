// fires/render/gl.hpp — the OpenGL 3.3 core API as the rendering library calls it.
//
// The entry points are linked directly from libOpenGL (GLVND): its dispatch forwards every call
// to the context current on the calling thread, whether EGL (headless) or GLX (a GLFW window)
// made it current, so no loader library is needed on Linux. Include this header, never <GL/gl.h>.
#pragma once

#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>

#include <string>

namespace fires::render {

/// Throws std::runtime_error naming `what` and the GL error when glGetError() reports one.
void check_gl(const char* what);

/// "GL 4.5 (Core Profile) Mesa 22.3.6 | llvmpipe (...)": version and renderer of the current context.
std::string gl_description();

}  // namespace fires::render
