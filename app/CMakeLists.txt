# app: the ibrac command line (server side: links everything).
add_library(ibrac_app STATIC commands.cc frame_io.cc simulate.cc)
target_link_libraries(ibrac_app PUBLIC volume ibr codec
  PRIVATE CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO TBB::tbb)
add_executable(ibrac main.cc)
target_link_libraries(ibrac PRIVATE ibrac_app)
