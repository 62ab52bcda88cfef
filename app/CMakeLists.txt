# app: what the user runs, one folder per job, dependencies one way (docs/architecture.md):
#   output    files appear only complete, PNG, the one-line error          (ibr, libpng)
#   remote    the client session (app_remote_client: ibr, codec, Asio, OpenSSL) and the server
#   pipeline  scene set-up, archive export, MP4, plate images, frame files (no CLI, no Qt)
#   eval      compare, sweep, simulate, the video-codec baselines (the evaluation, FFmpeg)
#   cli       the command lines: ibrac (one file per subcommand) and ibrac-decode
add_subdirectory(output)
add_subdirectory(remote)
add_subdirectory(pipeline)
add_subdirectory(eval)
add_subdirectory(cli)
