#include "server/render/gl_api.h"

#include <string>

namespace mocap {

StatusOr<GlApi> LoadGlApi(const std::function<GlProc(const char*)>& get_proc) {
  GlApi api;
#define MOCAP_GL_LOAD(ret, name, args)                                                   \
  {                                                                                      \
    const GlProc proc = get_proc("gl" #name);                                            \
    if (proc == nullptr) return Error{"OpenGL entry point gl" #name " is not available"}; \
    api.name = reinterpret_cast<ret(*) args>(proc);                                      \
  }
  MOCAP_GL_FUNCTIONS(MOCAP_GL_LOAD)
#undef MOCAP_GL_LOAD
  return api;
}

}  // namespace mocap
