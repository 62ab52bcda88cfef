# codec: bit-exact serialization. Depends on ibr types, zlib, zstd, libaom, libjxl (and nlohmann_json,
# header-only, for the study list).
add_library(codec STATIC camera_coder.cc av1_coder.cc av1_unit.cc meta_dictionary.cc depth_coder.cc warp_video.cc rate_control.cc lookahead_video.cc raw_sequence.cc entropy.cc plane_coder.cc jpeg_xl.cc
  residual_coder.cc archive.cc archive_decoder.cc
  correction_coder.cc frame_payload.cc net_message.cc study_list.cc dav1d_decoder.cc ycocg_r.cc)
target_link_libraries(codec PUBLIC ibr PRIVATE ZLIB::ZLIB zstd::libzstd_shared PkgConfig::AOM
  PkgConfig::DAV1D PkgConfig::JXL PkgConfig::HWY TBB::tbb nlohmann_json::nlohmann_json)
