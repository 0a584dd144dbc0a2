// Shading-frequency and interpolation variants of the raster pipeline, chosen by defines:
//   SL_SHADING = SL_SHADING_FLAT | SL_SHADING_GOURAUD | SL_SHADING_PHONG
//   SL_INTERPOLATION = SL_INTERP_PERSPECTIVE | SL_INTERP_AFFINE
//   SL_OUTPUT = SL_OUTPUT_RADIANCE | SL_OUTPUT_UV | SL_OUTPUT_NORMAL (inspection of the varyings)
#ifndef SHADELAB_VARIANTS_GLSL
#define SHADELAB_VARIANTS_GLSL

#define SL_SHADING_FLAT 0
#define SL_SHADING_GOURAUD 1
#define SL_SHADING_PHONG 2
#define SL_INTERP_PERSPECTIVE 0
#define SL_INTERP_AFFINE 1
#define SL_OUTPUT_RADIANCE 0
#define SL_OUTPUT_UV 1
#define SL_OUTPUT_NORMAL 2

#ifndef SL_SHADING
#define SL_SHADING SL_SHADING_PHONG
#endif
#ifndef SL_INTERPOLATION
#define SL_INTERPOLATION SL_INTERP_PERSPECTIVE
#endif
#ifndef SL_OUTPUT
#define SL_OUTPUT SL_OUTPUT_RADIANCE
#endif
// Scene features (RasterRenderer): per-pixel uv and COLOR_0 for textures and vertex colours, and
// alpha cut-outs. Without cut-outs the fragment shader declares that it runs after the depth test.
#ifndef SL_MATERIAL_INPUTS
#define SL_MATERIAL_INPUTS 1
#endif
#ifndef SL_ALPHA_MASK
#define SL_ALPHA_MASK 1
#endif
// Double-sided surfaces: back faces are drawn (no culling) and shaded with the normal flipped.
// Without them every drawn face is a front face.
#ifndef SL_DOUBLE_SIDED
#define SL_DOUBLE_SIDED 1
#endif
// Varyings only a variant reads are declared: lavapipe interpolates whatever is declared. The
// tangent frame only where the model reads X or Y or a normal map bends N (SL_NEEDS_TANGENT).
#ifndef SL_NEEDS_TANGENT
#define SL_NEEDS_TANGENT 1
#endif
// The AOV pass (raster/aov.frag, with the Phong variant's vertex stage) reads uv and COLOR_0 always.
#ifndef SL_AOV_PASS
#define SL_AOV_PASS 0
#endif
#define SL_NEEDS_UV (SL_MATERIAL_INPUTS || SL_OUTPUT == SL_OUTPUT_UV || SL_AOV_PASS)
#define SL_NEEDS_COLOR (SL_MATERIAL_INPUTS || SL_AOV_PASS)

// The model's parameters come from a dynamic uniform buffer holding the draw's set (the generated
// sl_brdf_model.glsl; the evaluation pipelines index a storage buffer of sets instead).
#define SL_BRDF_PARAMS_UNIFORM

// The qualifier every interpolated varying carries.
#if SL_SHADING == SL_SHADING_FLAT
#define SL_VARYING flat
#elif SL_INTERPOLATION == SL_INTERP_AFFINE
#define SL_VARYING noperspective
#else
#define SL_VARYING smooth
#endif

#endif
