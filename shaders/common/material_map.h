// The glTF material quantities a model parameter's {map} tag can name (docs/brdfs.md). Shared by
// C++ (the parser turns tags into these ids) and GLSL (common/material_map.glsl evaluates them).
#ifndef SHADELAB_MATERIAL_MAP_H
#define SHADELAB_MATERIAL_MAP_H

#define MAP_NONE 0
#define MAP_BASE_COLOR 1
#define MAP_DIFFUSE_COLOR 2
#define MAP_SPECULAR_COLOR 3
#define MAP_METALLIC 4
#define MAP_ROUGHNESS 5
#define MAP_ALPHA 6
#define MAP_BLINN_EXPONENT 7
#define MAP_PHONG_EXPONENT 8
#define MAP_SPECULAR_F0 9
#define MAP_IOR 10
#define MAP_SLOPE_SIGMA 11
#define MAP_COUNT 12
// Slot tags of the raster pipelines' specialisation constants (RasterRenderer): "every instance
// has the same fixed value, given as constants" and "the instances differ: read the tag from the
// slot's w".
#define MAP_BAKED 254
#define MAP_PER_INSTANCE 255

#endif
