# n3dmm::model: geometry, data and learning. Links no GL and no ImGui: the CLI and the GUI share it.
# Sources are globbed per concern folder so that new concept files need no list edits.

file(GLOB_RECURSE N3DMM_MODEL_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/geometry/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/data/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/nn/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/distributed/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/training/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp)

add_library(n3dmm_model STATIC ${N3DMM_MODEL_SOURCES})
add_library(n3dmm::model ALIAS n3dmm_model)
target_include_directories(n3dmm_model PUBLIC ${PROJECT_SOURCE_DIR})
# Debian's libstb-dev puts the headers in /usr/include/stb; we implement the parts we use ourselves.
find_path(N3DMM_STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
target_include_directories(n3dmm_model SYSTEM PRIVATE ${N3DMM_STB_INCLUDE_DIR})
# Torch's imported targets carry its include folders, so its headers count as system headers.
target_link_libraries(n3dmm_model PUBLIC ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX Threads::Threads PRIVATE n3dmm_warnings)
# OpenMesh's half-edge structure carries the isotropic remesher that builds the default head template.
find_package(OpenMesh REQUIRED)
target_link_libraries(n3dmm_model PRIVATE OpenMeshCore)
