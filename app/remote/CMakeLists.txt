# The remote session. app_remote_client is what a thin client needs (framed messages over TCP or
# TLS, the session, the shaped link): ibr, codec and Asio only, no scene or volume code
# (tests/check_deps.cmake). app_remote_server is `ibrac serve`: the scene, the catalog, the PACS.
add_library(app_remote_client STATIC remote_io.cc remote_client.cc link_shaper.cc)
target_link_libraries(app_remote_client PUBLIC codec ibr PRIVATE fmt::fmt TBB::tbb asio_standalone
  OpenSSL::SSL OpenSSL::Crypto)

add_library(app_remote_server STATIC remote_server.cc remote_catalog.cc)
target_link_libraries(app_remote_server PUBLIC app_pipeline app_remote_client pacs
  PRIVATE fmt::fmt asio_standalone)
