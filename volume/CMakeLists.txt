# volume: the Volume, loaders (ITK, VTK), transfer functions, phantoms and R_M.
add_library(volume STATIC
  volume.cc transfer_function.cc phantom.cc macro_cell_grid.cc ray_caster.cc
  volume_io.cc dicom_slices.cc volume_io_itk.cc volume_io_vti.cc reader_process.cc
  surface_mesh.cc surface_io_vtk.cc surface_tracer.cc sample_batch.cc entry_depths.cc)
target_link_libraries(volume PUBLIC ibr TBB::tbb ZLIB::ZLIB
  PRIVATE nlohmann_json::nlohmann_json ${ITK_LIBRARIES}
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOGeometry VTK::IOPLY VTK::IOLegacy
  VTK::FiltersCore VTK::FiltersGeneral embree PkgConfig::HWY)
# ITK's include directories and IO factory registration (ENVIRONMENT.md pitfall 5) only for
# the ITK translation unit's target.
target_include_directories(volume PRIVATE ${ITK_INCLUDE_DIRS})
include(${ITK_USE_FILE})
