#version 330 core
// microbed renderer: one 2-D batch in pixel coordinates (origin top-left, y down).
layout(location = 0) in vec2 a_pos;   // pixels
layout(location = 1) in vec2 a_uv;    // atlas texel coords (text) or local [-1,1]^2 (rods, discs)
layout(location = 2) in vec4 a_col;   // straight (non-premultiplied) RGBA
layout(location = 3) in float a_mode; // primitive kind (the canvas splits draws by it)
uniform vec2 u_size;                  // framebuffer size, pixels
out vec2 v_uv;
out vec4 v_col;
void main() {
  gl_Position = vec4(a_pos.x / u_size.x * 2.0 - 1.0, 1.0 - a_pos.y / u_size.y * 2.0, 0.0, 1.0);
  v_uv = a_uv;
  v_col = a_col;
}
