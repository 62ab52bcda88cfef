# codec: bit-exact serialization. Depends on ibr types and zlib only.
add_library(codec STATIC codec.cc camera_coder.cc raw_sequence.cc)
target_link_libraries(codec PUBLIC ibr PRIVATE ZLIB::ZLIB)
