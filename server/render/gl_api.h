// The OpenGL 1.x (compatibility profile) entry points the scene renderer uses, as a table of
// function pointers that each back-end fills from its own context's GetProcAddress
// (OSMesaGetProcAddress, glfwGetProcAddress).
//
// Why a table and not plain gl* calls: on Debian 12 (Mesa 22, glvnd) libOSMesa.so.8 and libGL.so.1
// both export gl* symbols. Calls that bind to glvnd's libGL draw nothing into an OSMesa context
// (the first library in link order wins), while libOSMesa's entries happen to work for a Mesa GLX
// context too but would not with another vendor's GLX. Loading the pointers per context works in
// every link order and with any vendor (docs/rendering.md has the experiment).
// Threading: a GlApi is valid on the thread and for the context it was loaded for.
// Failure: LoadGlApi returns an Error naming the first entry point that is missing.
#pragma once

#include <GL/gl.h>

#include <functional>

#include "common/util/status.h"

namespace mocap {

#define MOCAP_GL_FUNCTIONS(X)                                                            \
  X(void, Viewport, (GLint, GLint, GLsizei, GLsizei))                                    \
  X(void, ClearColor, (GLclampf, GLclampf, GLclampf, GLclampf))                          \
  X(void, Clear, (GLbitfield))                                                           \
  X(void, MatrixMode, (GLenum))                                                          \
  X(void, LoadIdentity, (void))                                                          \
  X(void, Ortho, (GLdouble, GLdouble, GLdouble, GLdouble, GLdouble, GLdouble))           \
  X(void, Enable, (GLenum))                                                              \
  X(void, Disable, (GLenum))                                                             \
  X(void, BlendFunc, (GLenum, GLenum))                                                   \
  X(void, LineWidth, (GLfloat))                                                          \
  X(void, Color4ub, (GLubyte, GLubyte, GLubyte, GLubyte))                                \
  X(void, Begin, (GLenum))                                                               \
  X(void, End, (void))                                                                   \
  X(void, Vertex2d, (GLdouble, GLdouble))                                                \
  X(void, TexCoord2f, (GLfloat, GLfloat))                                                \
  X(void, GenTextures, (GLsizei, GLuint*))                                               \
  X(void, DeleteTextures, (GLsizei, const GLuint*))                                      \
  X(void, BindTexture, (GLenum, GLuint))                                                 \
  X(void, TexParameteri, (GLenum, GLenum, GLint))                                        \
  X(void, TexEnvi, (GLenum, GLenum, GLint))                                              \
  X(void, TexImage2D,                                                                    \
    (GLenum, GLint, GLint, GLsizei, GLsizei, GLint, GLenum, GLenum, const GLvoid*))      \
  X(void, PixelStorei, (GLenum, GLint))                                                  \
  X(void, ReadPixels, (GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, GLvoid*))         \
  X(void, ReadBuffer, (GLenum))                                                          \
  X(void, Finish, (void))                                                                \
  X(GLenum, GetError, (void))                                                            \
  X(const GLubyte*, GetString, (GLenum))

struct GlApi {
#define MOCAP_GL_MEMBER(ret, name, args) ret(*name) args = nullptr;
  MOCAP_GL_FUNCTIONS(MOCAP_GL_MEMBER)
#undef MOCAP_GL_MEMBER
};

using GlProc = void (*)();
// `get_proc("glClear")` must return the entry point for the current context, or null.
StatusOr<GlApi> LoadGlApi(const std::function<GlProc(const char*)>& get_proc);

}  // namespace mocap
