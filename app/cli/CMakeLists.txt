# The command lines. ibrac-decode is the client side (archive to PNG, no VTK, ITK, Qt or model
# renderer: tests/decoder_deps.sh); ibrac the server side, one file per subcommand.
add_library(ibrac_decode STATIC decode_command.cc)
target_link_libraries(ibrac_decode PUBLIC codec ibr app_output PRIVATE CLI11::CLI11 fmt::fmt)
add_executable(ibrac-decode decode_main.cc)
target_link_libraries(ibrac-decode PRIVATE ibrac_decode)

add_library(ibrac_cli STATIC commands.cc command_line.cc info_command.cc render_command.cc
  path_command.cc phantom_command.cc tf_command.cc simulate_command.cc encode_command.cc
  compare_command.cc serve_command.cc connect_command.cc verify_command.cc demo_command.cc)
target_link_libraries(ibrac_cli PUBLIC app_eval app_remote_server app_remote_client ibrac_decode
  PRIVATE CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json TBB::tbb)
add_executable(ibrac main.cc)
target_link_libraries(ibrac PRIVATE ibrac_cli)
# The child reader (volume/reader_process.h): the loaders alone, next to ibrac in bin/.
add_executable(ibrac-reader reader_main.cc)
target_link_libraries(ibrac-reader PRIVATE volume)
add_dependencies(ibrac ibrac-reader)
