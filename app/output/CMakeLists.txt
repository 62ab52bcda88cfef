# What every command line writes: files that appear only complete, PNG images, the error line.
add_library(app_output STATIC file_output.cc png_writer.cc)
target_link_libraries(app_output PUBLIC ibr PRIVATE PNG::PNG)
