# ui: the Qt GUI (issue 6 builds the window on this). Image conversions for its panes so far.
find_package(Qt5 5.15 REQUIRED COMPONENTS Gui)
add_library(ui STATIC frame_image.cc)
target_link_libraries(ui PUBLIC ibr Qt5::Gui)
