#version 330 core
// microbed renderer: flat fills, FreeType glyphs from the atlas, shaded rods, anti-aliased discs.
// The canvas compiles this file once per primitive kind with MODE defined (0 flat, 1 glyph, 2 shaded
// rod, 3 disc) and draws runs of equal kind with their own program, so the common flat fill costs one
// colour write per pixel on llvmpipe (no divergent branches).
in vec2 v_uv;
in vec4 v_col;
uniform sampler2D u_atlas;  // R8 glyph coverage
out vec4 o_col;

// A rod seen side-on: a cylinder lit from the upper left. The factor is exactly 1 on the rod's axis
// (u = 0), so the centre pixel shows the colour-map colour itself; the specular band sits at u = -0.5.
vec3 shade_rod(vec3 base, vec2 uv) {
  float u = clamp(uv.x, -1.0, 1.0);
  float n = sqrt(max(0.0, 1.0 - u * u));
  float lambert = max(0.0, -0.55 * u + 0.835 * n);  // L = (-0.55, 0, 0.835), |L| = 1
  float f = 0.3 + 0.7 * lambert / 0.835;
  float spec = 0.35 * exp(-pow((u + 0.5) / 0.14, 2.0));
  vec3 c = base * f + vec3(spec);
  // Dark outline one pixel wide (not on rods too small to carry one).
  vec2 fw = max(fwidth(uv), vec2(1e-6));
  float ex = (1.0 - abs(uv.x)) / fw.x;
  float ey = (2.0 / fw.y > 8.0) ? (1.0 - abs(uv.y)) / fw.y : 1e9;
  return mix(c * 0.35, c, clamp(min(ex, ey) - 0.5, 0.0, 1.0));
}

void main() {
  vec4 c = v_col;
#if MODE == 1
  c.a *= texture(u_atlas, v_uv).r;
#elif MODE == 2
  c.rgb = shade_rod(c.rgb, v_uv);
#elif MODE == 3
  float r = length(v_uv);
  float aa = max(fwidth(r), 1e-4);
  c.a *= 1.0 - smoothstep(1.0 - aa, 1.0, r);
#endif
  o_col = c;
}
