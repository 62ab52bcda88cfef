# ibr: cameras, frames, camera paths, the model-renderer interface. No VTK, ITK or Qt.
add_library(ibr STATIC status.cc vec.cc camera.cc camera_path.cc)
target_include_directories(ibr PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ibr PRIVATE nlohmann_json::nlohmann_json)
