#include "renderer/gl_api.h"

namespace monofrontier::renderer {

Status GlApi::Load(ProcLoader loader) {
#define MF_GL_LOAD(type, name)                                          \
  name = reinterpret_cast<type>(loader("gl" #name));                    \
  if (name == nullptr) return Error{"OpenGL entry point gl" #name " not found"};
  MF_GL_FUNCTIONS(MF_GL_LOAD)
#undef MF_GL_LOAD
  return Status::Ok();
}

}  // namespace monofrontier::renderer
