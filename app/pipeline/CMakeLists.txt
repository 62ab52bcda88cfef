# The pipeline around the method: a scene from a volume (R_M, the path, the encoder's settings),
# archive export of both codings, MP4 export (libavformat), plate images and frame files. No
# command line and no Qt: the CLI, the server and the GUI all drive it.
add_library(app_pipeline STATIC scene_setup.cc archive_encode.cc archive_export.cc
  video_encode.cc video_export.cc plate_images.cc frame_io.cc live_session.cc
  live_worker.cc)
target_link_libraries(app_pipeline PUBLIC volume ibr codec app_output
  PRIVATE fmt::fmt nlohmann_json::nlohmann_json OpenEXR::OpenEXR TBB::tbb PkgConfig::FFMPEG)
