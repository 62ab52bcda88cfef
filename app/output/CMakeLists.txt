# What every command line writes: files that appear only complete, PNG images, the error line;
# and how its heap keeps frame buffers.
add_library(app_output STATIC file_output.cc heap.cc png_writer.cc)
target_link_libraries(app_output PUBLIC ibr PRIVATE PNG::PNG)
