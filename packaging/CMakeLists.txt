# Installation layout and the .deb (CPack). The installed programs find their resources relative to
# their own location (bin/../share/n3dmm), so the package works from any prefix.
include(GNUInstallDirs)

install(TARGETS n3dmm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET n3dmm-explorer)
  install(TARGETS n3dmm-explorer n3dmm-render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES n3dmm-explorer.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES n3dmm.png DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/256x256/apps)
endif()
install(FILES ${PROJECT_SOURCE_DIR}/resources/default-face-model.n3dmm DESTINATION ${CMAKE_INSTALL_DATADIR}/n3dmm)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/neural3dmm/neural3dmm_reader.py DESTINATION ${CMAKE_INSTALL_DATADIR}/n3dmm)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME n3dmm)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "n3dmm developers <n3dmm@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Neural 3D Morphable Models on the CPU: explorer and command line")
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
  "Spiral-convolution mesh autoencoders and mesh WGANs for registered 3D faces and bodies.\n n3dmm-explorer: latent sliders, error heatmaps, latent operations, export and background training.\n n3dmm: datasets, training, evaluation against PCA, sampling, sample metrics and export.")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
# Depends from the linked libraries (dpkg-shlibdeps), plus OpenBLAS, which LibTorch loads at run time
# (without it matrix products fall back to the reference BLAS, about 7x slower).
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libopenblas0-pthread")
# Only `n3dmm import-neural3dmm` runs Python (to read the reference code's PyTorch checkpoints).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-torch, python3-numpy, python3-scipy")
include(CPack)
