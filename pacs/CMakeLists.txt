# pacs: studies from a DICOMweb server (QIDO-RS, WADO-RS over libcurl) and their cache on the
# server's disk. Server side only: the client never links it.
find_package(CURL REQUIRED)
add_library(pacs STATIC dicomweb.cc series_cache.cc)
target_link_libraries(pacs PUBLIC codec ibr PRIVATE CURL::libcurl nlohmann_json::nlohmann_json)
