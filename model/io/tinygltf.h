#pragma once
// tinygltf (Debian's libtinygltf-dev header) as n3dmm configures it: no image codecs, since exported
// meshes carry no textures. Every translation unit that uses tinygltf includes this header, never
// <tiny_gltf.h> directly, so that the class layout matches the one implementation in
// tinygltf_implementation.cpp.
#ifndef TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE
#endif
#ifndef TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#endif
#ifndef TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#endif
#include <tiny_gltf.h>
