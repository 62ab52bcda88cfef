# Benchmarks: macro tools that compare against a baseline in the same run (docs/benchmarks.md).
add_executable(rm_vs_vtk rm_vs_vtk.cc)
target_link_libraries(rm_vs_vtk PRIVATE volume CLI11::CLI11 fmt::fmt OpenImageIO::OpenImageIO
  TBB::tbb VTK::RenderingCore VTK::RenderingVolume VTK::RenderingVolumeOpenGL2
  VTK::RenderingOpenGL2 VTK::CommonDataModel VTK::InteractionStyle)
vtk_module_autoinit(TARGETS rm_vs_vtk MODULES VTK::RenderingCore VTK::RenderingVolume
  VTK::RenderingVolumeOpenGL2 VTK::RenderingOpenGL2 VTK::InteractionStyle)

find_package(benchmark REQUIRED)
add_executable(ray_caster_bench ray_caster_bench.cc)
target_link_libraries(ray_caster_bench PRIVATE volume benchmark::benchmark TBB::tbb)

add_executable(codec_compare codec_compare.cc)
target_link_libraries(codec_compare PRIVATE volume codec CLI11::CLI11 fmt::fmt OpenImageIO::OpenImageIO)

add_executable(remote_load remote_load.cc)
target_link_libraries(remote_load PRIVATE app_remote_client CLI11::CLI11 fmt::fmt)
add_executable(remote_soak remote_soak.cc)
target_link_libraries(remote_soak PRIVATE app_remote_client CLI11::CLI11 fmt::fmt)
# A short soak as a test (the 30-minute run: docs/testing.md): good clients coming and going
# with misbehaving ones, zero errors, no descriptor kept.
if(IBRAC_BUILD_TESTS)
  add_test(NAME soak_short COMMAND ${PROJECT_SOURCE_DIR}/scripts/soak.sh 20 5
    ${CMAKE_BINARY_DIR}/test_tmp/soak)
  set_tests_properties(soak_short PROPERTIES TIMEOUT 120 ENVIRONMENT "BIN=$<TARGET_FILE_DIR:ibrac>")
endif()

add_executable(reader_process_bench reader_process_bench.cc)
target_link_libraries(reader_process_bench PRIVATE volume)

add_executable(two_reference_oracle two_reference_oracle.cc)
target_link_libraries(two_reference_oracle PRIVATE app_pipeline CLI11::CLI11 fmt::fmt)

add_executable(warp_quality warp_quality.cc)
target_link_libraries(warp_quality PRIVATE app_pipeline CLI11::CLI11 fmt::fmt)

add_executable(preview_speed preview_speed.cc)
target_link_libraries(preview_speed PRIVATE codec app_output CLI11::CLI11 fmt::fmt)

add_executable(warp_structure warp_structure.cc)
target_link_libraries(warp_structure PRIVATE app_pipeline CLI11::CLI11 fmt::fmt)

add_executable(live_speed live_speed.cc)
target_link_libraries(live_speed PRIVATE app_pipeline CLI11::CLI11 fmt::fmt)
