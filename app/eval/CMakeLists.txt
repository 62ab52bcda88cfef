# The evaluation: `ibrac compare`, `sweep` and `simulate`, and the video codecs measured against
# (libavcodec: MPEG-1, x264, x265, libaom, SVT-AV1; CharLS: JPEG-LS near-lossless; libjpeg and
# giflib: Fig. 6's still images).
add_library(app_eval STATIC compare.cc compare_video.cc image_baselines.cc jpegls_baseline.cc
  simulate.cc video_baseline.cc)
target_link_libraries(app_eval PUBLIC app_pipeline PRIVATE fmt::fmt nlohmann_json::nlohmann_json
  TBB::tbb PkgConfig::FFMPEG PkgConfig::CHARLS JPEG::JPEG GIF::GIF)
