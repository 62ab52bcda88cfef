cmake_policy(VERSION 3.20)
# Fails when ibr/ or codec/ names VTK, ITK or Qt (or codec/ the PACS client) in its CMakeLists or
# its sources' includes.
foreach(dir ibr codec)
  file(GLOB files ${ROOT}/${dir}/*.h ${ROOT}/${dir}/*.cc ${ROOT}/${dir}/CMakeLists.txt)
  foreach(f ${files})
    file(READ ${f} text)
    if(text MATCHES "#include <(vtk|itk|Q[A-Z]|curl/)" OR text MATCHES "VTK::|ITK_LIBRARIES|Qt5::|CURL::|#include \"pacs/")
      message(FATAL_ERROR "${f} depends on VTK, ITK or Qt: the decoder side must not")
    endif()
  endforeach()
endforeach()
message(STATUS "ibr/ and codec/ are free of VTK, ITK and Qt")

# The thin client's sources reach no scene, volume or model renderer through an include either
# (issue 13: remote_client.cc once reached volume/ray_caster.h through app/remote.h): their
# includes, followed through app/ headers, name nothing of app/scene_setup.h or volume/.
# Nor the PACS client (pacs/, libcurl: the server's side).
set(client_files connect.h remote_client.h remote_client.cc remote_io.h remote_io.cc png_writer.h
  png_writer.cc file_output.h file_output.cc decode_command.h decode_command.cc link_shaper.h
  link_shaper.cc decode_main.cc)
set(seen "")
set(queue ${client_files})
while(queue)
  list(POP_FRONT queue f)
  if(f IN_LIST seen OR NOT EXISTS ${ROOT}/app/${f})
    continue()
  endif()
  list(APPEND seen ${f})
  file(STRINGS ${ROOT}/app/${f} includes REGEX "^#include \"")
  foreach(line ${includes})
    string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" inc "${line}")
    if(inc MATCHES "^volume/|^pacs/|^app/scene_setup.h|^app/remote.h|^app/remote_catalog.h|^ui/")
      message(FATAL_ERROR "app/${f} includes ${inc}: the client side must not reach the scene")
    endif()
    if(inc MATCHES "^app/(.+)$")
      list(APPEND queue ${CMAKE_MATCH_1})
    endif()
  endforeach()
endwhile()
message(STATUS "the client side (${seen}) includes no scene or volume header")
