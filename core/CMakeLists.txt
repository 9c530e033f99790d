# burrow_core: the headless library. No Qt, no VTK (checked by tests/core/CMakeLists.txt).


configure_file(include/burrow/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/burrow/version.h
               @ONLY)

add_library(burrow_core SHARED
  src/progress.cpp
  src/model/volume.cpp
  src/model/grain_table.cpp
  src/model/porosity_queries.cpp
  src/model/avatar.cpp
  src/model/project.cpp
  src/model/large_array.cpp
  src/params/parameters.cpp
  src/params/parameters_io.cpp
  src/io/atomic_file.cpp
  src/io/file_guard.cpp
  src/io/hdf5_file.cpp
  src/io/project_file.cpp
  src/io/project_seal.cpp
  src/io/volume_io.cpp
  src/io/scan_slabs.cpp
  src/io/tiff_volume.cpp
  src/io/raw_volume.cpp
  src/io/hdf5_volume.cpp
  src/io/png.cpp
  src/segment/label_statistics.cpp
  src/segment/segmentation.cpp
  src/segment/marker_watershed.cpp
  src/segment/denoise.cpp
  src/segment/grain_shape.cpp
  src/segment/label_contacts.cpp
  src/avatar/level_set.cpp
  src/avatar/build_avatars.cpp
  src/avatar/contraction.cpp
  src/segment/grain_stage.cpp
  src/segment/container_detection.cpp
  src/segment/porosity.cpp
  src/segment/label_repair.cpp
  src/avatar/surface_mesh.cpp
  src/io/mesh_io.cpp
  src/io/grain_csv.cpp
  src/io/removal_import.cpp
  src/io/tunnel_export.cpp
  src/tunnel/ks_test.cpp
  src/tunnel/spline.cpp
  src/tunnel/cross_section.cpp
  src/tunnel/tunnels.cpp
  src/tunnel/centrelines.cpp
  src/tunnel/dug_space.cpp
  src/tunnel/wall_radius.cpp
  src/tunnel/wall_fit.cpp
  src/tunnel/straight_segments.cpp
  src/tunnel/camera_path.cpp
  src/tunnel/knot_edit.cpp
  src/avatar/slice_labels.cpp
  src/io/scan_files.cpp
  src/tunnel/statistics.cpp
  src/io/lsdem_morphology.cpp
  src/io/vdb_export.cpp
  src/synth/starter_sample.cpp
  src/synth/sphere_packing.cpp
  src/synth/granular_sample.cpp
  src/synth/experiment.cpp
  src/analysis/evaluate.cpp
  src/analysis/tunnel_forces.cpp
  src/analysis/exposed_grains.cpp
  src/analysis/angle_of_repose.cpp
  src/track/reference_model.cpp
  src/track/frame_image.cpp
  src/track/registration.cpp
  src/track/rigid_math.cpp
  src/track/removal_detection.cpp
  src/track/local_shifts.cpp
  src/track/moved_grains.cpp
  src/track/track_stage.cpp
  src/dem/model.cpp
  src/dem/contact_damping.cpp
  src/dem/shapes.cpp
  src/dem/broad_phase.cpp
  src/dem/contact_kernel.cpp
  src/dem/bond_kernel.cpp
  src/dem/simulation.cpp
  src/dem/checkpoint.cpp
  src/dem/verification.cpp
  src/dem/verification_production.cpp
  src/dem/simulate_stage.cpp
  src/dem/benchmark.cpp
  src/dem/settled_packing.cpp
  src/dem/arching.cpp
  src/dem/pile.cpp
  src/dem/silo.cpp
)
add_library(Burrow::core ALIAS burrow_core)
# The narrow phase and bond creation are the hot loops; their figures in
# docs/performance.md were measured at -O3. No fast-math: results stay bit-identical
# across builds of the same compiler.
set_source_files_properties(src/dem/contact_kernel.cpp src/dem/bond_kernel.cpp PROPERTIES
  COMPILE_OPTIONS $<$<CONFIG:Release,RelWithDebInfo>:-O3>)
set_target_properties(burrow_core PROPERTIES
  OUTPUT_NAME burrow-core
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(burrow_core
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  PRIVATE src ${ITK_INCLUDE_DIRS})
target_link_libraries(burrow_core
  PRIVATE burrow_warnings HDF5::HDF5 Eigen3::Eigen tomlplusplus::tomlplusplus TIFF::TIFF ZLIB::ZLIB TBB::tbb OpenVDB::openvdb ${ITK_LIBRARIES}
          nlohmann_json::nlohmann_json)

# Only registration includes ITK's headers (see BURROW_ITK_CLANG_OPTIONS).
set_source_files_properties(src/track/registration.cpp PROPERTIES
  COMPILE_OPTIONS "${BURROW_ITK_CLANG_OPTIONS}")

install(TARGETS burrow_core
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/burrow COMPONENT runtime NAMELINK_SKIP)
