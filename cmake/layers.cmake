# The folders that are layers, bottom up, and which folders each one builds on. A layer includes and
# links only the layers it lists, directly or through them; cmake/check_layers.cmake fails the build on
# any other include, so an include against the order (a cycle in the making) stops CI.
set(N3DMM_MODEL_LAYERS
  model/core          # atomic files, random numbers, colour maps, durations, installed files
  model/geometry      # meshes and their I/O, decimation, the hierarchy, spirals, subdivision, roughness
  model/data          # datasets, .npy, the procedural heads
  model/nn            # convolutions, pooling, the autoencoder, PCA, CPU tuning
  model/distributed   # the ranks of a data-parallel run (c10d + Gloo)
  model/metrics       # reconstruction errors, sample quality (MMD, coverage, 1-NNA)
  model/latent        # latent samplers (Gaussian, mixture, latent GAN) and semantic directions
  model/format        # the model file: archive and checkpoint
  model/inference     # decoding a loaded model: morphable model, generators, sampling, latent space
  model/io            # exporters, images, plots, reports
  model/training      # the trainers
  model/interop       # the reference code's files
)
set(N3DMM_LAYERS ${N3DMM_MODEL_LAYERS} renderer ui app)

set(N3DMM_USES_model/core)
set(N3DMM_USES_model/geometry model/core)
set(N3DMM_USES_model/data model/geometry)
set(N3DMM_USES_model/nn model/geometry)
set(N3DMM_USES_model/distributed)
set(N3DMM_USES_model/metrics)
set(N3DMM_USES_model/latent model/nn)
set(N3DMM_USES_model/format model/data model/latent)
set(N3DMM_USES_model/inference model/format)
set(N3DMM_USES_model/io model/inference model/metrics)
set(N3DMM_USES_model/training model/inference model/distributed model/metrics)
set(N3DMM_USES_model/interop model/format)
set(N3DMM_USES_renderer ${N3DMM_MODEL_LAYERS})
set(N3DMM_USES_ui ${N3DMM_MODEL_LAYERS})
set(N3DMM_USES_app ${N3DMM_MODEL_LAYERS} renderer ui)

# model/ never reaches the GPU or the windowing code.
set(N3DMM_FORBIDDEN_INCLUDES_model "imgui|GL/|GLFW/|epoxy/|glad|glm/")

# N3DMM_BELOW_<layer>: every layer <layer> builds on, directly or through others.
foreach(layer IN LISTS N3DMM_LAYERS)
  set(N3DMM_BELOW_${layer})
  foreach(used IN LISTS N3DMM_USES_${layer})
    list(APPEND N3DMM_BELOW_${layer} ${used} ${N3DMM_BELOW_${used}})
  endforeach()
  list(REMOVE_DUPLICATES N3DMM_BELOW_${layer})
endforeach()
