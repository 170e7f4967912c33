// The one translation unit that compiles tinygltf's implementation (JSON through nlohmann-json3-dev).
#define TINYGLTF_IMPLEMENTATION
#include "model/io/tinygltf.h"
