// tinygltf's implementation (the only TU that defines TINYGLTF_IMPLEMENTATION).
#include <fstream>  // the serialiser uses it; TINYGLTF_NO_FS leaves it out

#define TINYGLTF_IMPLEMENTATION
#include "scene/gltf_tinygltf.h"
