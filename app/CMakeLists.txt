# app: the command lines. ibrac_decode is the client side (ibr, codec, libpng: no VTK, ITK, Qt
# or model renderer); ibrac_app is the server side and links everything.
add_library(ibrac_decode STATIC decode_command.cc file_output.cc png_writer.cc remote_io.cc remote_client.cc
  link_shaper.cc)
target_link_libraries(ibrac_decode PUBLIC codec ibr PRIVATE PNG::PNG CLI11::CLI11 fmt::fmt TBB::tbb
  asio_standalone OpenSSL::SSL OpenSSL::Crypto)
add_executable(ibrac-decode decode_main.cc)
target_link_libraries(ibrac-decode PRIVATE ibrac_decode)

add_library(ibrac_app STATIC commands.cc frame_io.cc simulate.cc archive_commands.cc
  scene_setup.cc plate_images.cc video_baseline.cc compare.cc archive_export.cc
  remote_server.cc remote_catalog.cc video_export.cc video_encode.cc compare_video.cc)
target_link_libraries(ibrac_app PUBLIC volume ibr codec pacs ibrac_decode
  PRIVATE CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO TBB::tbb
  PkgConfig::FFMPEG asio_standalone)
add_executable(ibrac main.cc)
target_link_libraries(ibrac PRIVATE ibrac_app)
