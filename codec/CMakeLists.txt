# codec: bit-exact serialization and checksums. Depends on ibr types and zlib only.
add_library(codec STATIC checksum.cc)
target_link_libraries(codec PUBLIC ibr PRIVATE ZLIB::ZLIB)
