#include "renderer/gl_api.h"

namespace monofrontier::renderer {

std::mutex& GlCallMutex() {
  // Never destroyed: a context may still be destroyed during exit.
  static std::mutex* const mutex = new std::mutex;
  return *mutex;
}

Status GlApi::Load(ProcLoader loader) {
#define MF_GL_LOAD(type, name)                                          \
  name.raw = reinterpret_cast<type>(loader("gl" #name));                \
  if (name.raw == nullptr) return Error{"OpenGL entry point gl" #name " not found"};
  MF_GL_FUNCTIONS(MF_GL_LOAD)
#undef MF_GL_LOAD
  return Status::Ok();
}

}  // namespace monofrontier::renderer
