#include "mrvs/render/gl_api.h"

#include <string>

#include "mrvs/common/error.h"
#include "mrvs/render/osmesa_library.h"

namespace mrvs::render {

namespace {

template <typename Fn>
void Fetch(Fn* out, const char* name) {
  OSMESAproc p = OsMesa().GetProcAddress(name);
  if (p == nullptr) throw RunError(std::string("OSMesa does not provide the OpenGL function ") + name);
  *out = reinterpret_cast<Fn>(p);
}

}  // namespace

GlApi GlApi::Load() {
  GlApi g;
#define MRVS_GL_FETCH(member) Fetch(&g.member, "gl" #member)
  MRVS_GL_FETCH(GetString);
  MRVS_GL_FETCH(GetError);
  MRVS_GL_FETCH(Viewport);
  MRVS_GL_FETCH(Enable);
  MRVS_GL_FETCH(Disable);
  MRVS_GL_FETCH(BlendFunc);
  MRVS_GL_FETCH(DrawArrays);
  MRVS_GL_FETCH(PixelStorei);
  MRVS_GL_FETCH(ReadPixels);
  MRVS_GL_FETCH(GenTextures);
  MRVS_GL_FETCH(BindTexture);
  MRVS_GL_FETCH(TexImage2D);
  MRVS_GL_FETCH(TexParameteri);
  MRVS_GL_FETCH(ActiveTexture);
  MRVS_GL_FETCH(CreateShader);
  MRVS_GL_FETCH(DeleteShader);
  MRVS_GL_FETCH(ShaderSource);
  MRVS_GL_FETCH(CompileShader);
  MRVS_GL_FETCH(GetShaderiv);
  MRVS_GL_FETCH(GetShaderInfoLog);
  MRVS_GL_FETCH(CreateProgram);
  MRVS_GL_FETCH(DeleteProgram);
  MRVS_GL_FETCH(AttachShader);
  MRVS_GL_FETCH(LinkProgram);
  MRVS_GL_FETCH(GetProgramiv);
  MRVS_GL_FETCH(GetProgramInfoLog);
  MRVS_GL_FETCH(UseProgram);
  MRVS_GL_FETCH(GetUniformLocation);
  MRVS_GL_FETCH(Uniform1i);
  MRVS_GL_FETCH(Uniform1f);
  MRVS_GL_FETCH(UniformMatrix4fv);
  MRVS_GL_FETCH(GenVertexArrays);
  MRVS_GL_FETCH(BindVertexArray);
  MRVS_GL_FETCH(GenBuffers);
  MRVS_GL_FETCH(BindBuffer);
  MRVS_GL_FETCH(BufferData);
  MRVS_GL_FETCH(BufferSubData);
  MRVS_GL_FETCH(VertexAttribPointer);
  MRVS_GL_FETCH(EnableVertexAttribArray);
  MRVS_GL_FETCH(GenerateMipmap);
  MRVS_GL_FETCH(GenFramebuffers);
  MRVS_GL_FETCH(BindFramebuffer);
  MRVS_GL_FETCH(CheckFramebufferStatus);
  MRVS_GL_FETCH(GenRenderbuffers);
  MRVS_GL_FETCH(BindRenderbuffer);
  MRVS_GL_FETCH(RenderbufferStorage);
  MRVS_GL_FETCH(FramebufferRenderbuffer);
#undef MRVS_GL_FETCH
  return g;
}

}  // namespace mrvs::render
