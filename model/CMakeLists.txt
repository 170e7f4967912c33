# n3dmm::model: geometry, data and learning. Links no GL and no ImGui: the CLI and the GUI share it.
# One static library per concept folder (n3dmm::model_core, n3dmm::model_geometry, ...), each linking the
# folders it builds on (cmake/layers.cmake), so the order is explicit; the include check enforces it.
# n3dmm::model is all of them.

function(n3dmm_model_library layer)
  get_filename_component(folder ${layer} NAME)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  set(target n3dmm_model_${folder})
  add_library(${target} STATIC ${sources})
  add_library(n3dmm::model_${folder} ALIAS ${target})
  target_include_directories(${target} PUBLIC ${PROJECT_SOURCE_DIR})
  foreach(used IN LISTS N3DMM_USES_${layer})
    get_filename_component(usedFolder ${used} NAME)
    target_link_libraries(${target} PUBLIC n3dmm_model_${usedFolder})
  endforeach()
  # Torch's imported targets carry its include folders, so its headers count as system headers.
  target_link_libraries(${target} PUBLIC ${TORCH_LIBRARIES} OpenMP::OpenMP_CXX Threads::Threads
    PRIVATE n3dmm_warnings)
  add_dependencies(${target} n3dmm_layer_check)
endfunction()

foreach(layer IN LISTS N3DMM_MODEL_LAYERS)
  n3dmm_model_library(${layer})
endforeach()

# oneDNN's sgemm runs the kernels' matrix products (model/nn/matrix_product.h): Debian's LibTorch links the
# same library for its own CPU kernels.
find_library(N3DMM_DNNL_LIBRARY dnnl REQUIRED)
find_path(N3DMM_DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.h REQUIRED)
target_include_directories(n3dmm_model_nn SYSTEM PRIVATE ${N3DMM_DNNL_INCLUDE_DIR})
target_link_libraries(n3dmm_model_nn PRIVATE ${N3DMM_DNNL_LIBRARY})

# OpenMesh's half-edge structure carries the isotropic remesher that builds the default head template.
find_package(OpenMesh REQUIRED)
target_link_libraries(n3dmm_model_geometry PRIVATE OpenMeshCore)
# Debian's libstb-dev puts the headers in /usr/include/stb; we implement the parts we use ourselves.
find_path(N3DMM_STB_INCLUDE_DIR stb_image_write.h PATH_SUFFIXES stb REQUIRED)
target_include_directories(n3dmm_model_io SYSTEM PRIVATE ${N3DMM_STB_INCLUDE_DIR})

add_library(n3dmm_model INTERFACE)
add_library(n3dmm::model ALIAS n3dmm_model)
foreach(layer IN LISTS N3DMM_MODEL_LAYERS)
  get_filename_component(folder ${layer} NAME)
  target_link_libraries(n3dmm_model INTERFACE n3dmm_model_${folder})
endforeach()
