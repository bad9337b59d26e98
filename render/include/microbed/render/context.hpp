#pragma once
// A headless OpenGL context (OSMesa, core profile >= 3.3) that owns its pixel buffer, and the table of
// GL entry points loaded through OSMesaGetProcAddress (Debian's libOSMesa does not export the GL 3+
// functions as symbols, so nothing links against GL prototypes).
//
// Three phases, as in Mesa's osdemo.c: create (constructor), draw (through gl()), read out
// (read_rgb(), which calls glFinish first). Non-copyable and non-movable: the context is current on the
// thread that created it and is destroyed with it.
#include <GL/glcorearb.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace microbed::render {

// Thrown when OSMesa cannot give us a context (commands map it to exit status 2).
class NoContextError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// Thrown for a bad argument such as an image size (one line naming the value and what is allowed).
class BadArgument : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// clang-format off
#define MICROBED_GL_FUNCS(X)                                                   \
  X(PFNGLGETSTRINGPROC, GetString)                                             \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                         \
  X(PFNGLGETERRORPROC, GetError)                                               \
  X(PFNGLVIEWPORTPROC, Viewport)                                               \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                           \
  X(PFNGLCLEARPROC, Clear)                                                     \
  X(PFNGLENABLEPROC, Enable)                                                   \
  X(PFNGLDISABLEPROC, Disable)                                                 \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                             \
  X(PFNGLFINISHPROC, Finish)                                                   \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                           \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                         \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                         \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                         \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                           \
  X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                                     \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                     \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                   \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                     \
  X(PFNGLCREATESHADERPROC, CreateShader)                                       \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                       \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                     \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                         \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                               \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                     \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                       \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                         \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                       \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                             \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                       \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                     \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                           \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                           \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                             \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                             \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                 \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                 \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                           \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                           \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                           \
  X(PFNGLBUFFERDATAPROC, BufferData)                                           \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                     \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                         \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                 \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                           \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                 \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                 \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                 \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                   \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                           \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                               \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                               \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)   \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                         \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                         \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)
// clang-format on

struct GlApi {
#define MICROBED_GL_MEMBER(type, name) type name = nullptr;
  MICROBED_GL_FUNCS(MICROBED_GL_MEMBER)
#undef MICROBED_GL_MEMBER
};

// Image sides we accept: large enough for the layouts' margins and text, small enough for llvmpipe
// (its limit is 16384) and for memory.
inline constexpr int kMinSide = 32, kMaxSide = 8192;

class Context {
 public:
  // Creates a core-profile context (>= 3.3) with a default framebuffer of width x height.
  // Throws BadArgument for a bad size and NoContextError when OSMesa fails.
  Context(int width, int height);
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  // Resize the default framebuffer (re-binds the context to a new buffer).
  void resize(int width, int height);
  int width() const { return w_; }
  int height() const { return h_; }
  const GlApi& gl() const { return gl_; }
  std::string version() const;   // GL_VERSION string
  std::string renderer() const;  // GL_RENDERER string
  // Make this context current on the calling thread.
  void make_current();
  // glFinish, then read the currently bound read framebuffer as tightly packed RGB, bottom row first.
  void read_rgb(std::vector<std::uint8_t>& out);

 private:
  void* ctx_ = nullptr;  // OSMesaContext
  std::vector<std::uint8_t> buffer_;
  int w_ = 0, h_ = 0;
  GlApi gl_;
};

// "WxH" -> (w, h); throws BadArgument naming the text and what is allowed.
void parse_size(const std::string& text, int& w, int& h);
// Throws BadArgument if w or h is outside [kMinSide, kMaxSide]; `what` names the option.
void check_size(int w, int h, const char* what = "size");

}  // namespace microbed::render
