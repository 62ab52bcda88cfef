# ui: the Qt GUI. `ui` holds the frame-to-QImage conversions (Qt Gui only); `ui_gui` the window,
# the model it shows (Study) and IbrPass, the VTK render pass of the main view.
# Qt and VTK are found in cmake/Dependencies.cmake.
add_library(ui STATIC frame_image.cc)
target_link_libraries(ui PUBLIC ibr Qt5::Gui)

add_library(ui_gui STATIC study.cc study_dialog.cc tf_editor.cc ibr_pass.cc remote_link.cc main_window.cc)
set_target_properties(ui_gui PROPERTIES AUTOMOC ON)
target_link_libraries(ui_gui PUBLIC ui app_pipeline app_remote_client Qt5::Widgets Qt5::Charts VTK::GUISupportQt
  VTK::RenderingOpenGL2 VTK::RenderingCore VTK::InteractionStyle PRIVATE fmt::fmt)

add_executable(ibrac-gui gui_main.cc)
target_link_libraries(ibrac-gui PRIVATE ui_gui)
vtk_module_autoinit(TARGETS ibrac-gui MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::GUISupportQt)
