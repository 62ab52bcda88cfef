# ibr: cameras, frames, camera paths, R_I, the encoder and decoder sides, the model-renderer
# interface. No heavy rendering, imaging or GUI library: the decoder side links this alone.
add_library(ibr STATIC status.cc vec.cc camera.cc camera_path.cc checksum.cc frame.cc
  image_based_renderer.cc ray_projection.cc references.cc encoder.cc decoder.cc path_encoder.cc span_planner.cc image_metrics.cc)
target_include_directories(ibr PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ibr PUBLIC TBB::tbb PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB PkgConfig::HWY)
