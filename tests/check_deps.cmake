cmake_policy(VERSION 3.20)
# The layout's dependency rules (docs/architecture.md), checked on the sources' includes and the
# CMakeLists (ctest decoder_side_has_no_heavy_deps; run by hand: cmake -DROOT=. -P this file).
#
# 1. ibr/ and codec/ name no VTK, ITK, Qt or libcurl, nor the PACS client.
foreach(dir ibr codec)
  file(GLOB files ${ROOT}/${dir}/*.h ${ROOT}/${dir}/*.cc ${ROOT}/${dir}/CMakeLists.txt)
  foreach(f ${files})
    file(READ ${f} text)
    if(text MATCHES "#include <(vtk|itk|Q[A-Z]|curl/)" OR text MATCHES "VTK::|ITK_LIBRARIES|Qt5::|CURL::|#include \"pacs/")
      message(FATAL_ERROR "${f} depends on VTK, ITK or Qt: the decoder side must not")
    endif()
  endforeach()
endforeach()

# 2. Every source of a decoder-side target (ibr, codec, app_output, app_remote_client and
# ibrac-decode), its includes followed through every project header they reach, names no scene,
# volume, model renderer, PACS, pipeline, GUI or heavy library header (remote_client.cc once
# reached volume/ray_caster.h through app/remote.h).
file(GLOB decoder_side RELATIVE ${ROOT} ${ROOT}/ibr/*.h ${ROOT}/ibr/*.cc ${ROOT}/codec/*.h
  ${ROOT}/codec/*.cc ${ROOT}/app/output/*.h ${ROOT}/app/output/*.cc)
list(APPEND decoder_side app/remote/remote_io.h app/remote/remote_io.cc app/remote/remote_client.h
  app/remote/remote_client.cc app/remote/link_shaper.cc app/cli/decode_command.h
  app/cli/decode_command.cc app/cli/decode_main.cc)
set(seen "")
set(queue ${decoder_side})
while(queue)
  list(POP_FRONT queue f)
  if(f IN_LIST seen)
    continue()
  endif()
  if(NOT EXISTS ${ROOT}/${f})
    message(FATAL_ERROR "check_deps.cmake names ${f}, which does not exist: update the list")
  endif()
  list(APPEND seen ${f})
  file(STRINGS ${ROOT}/${f} includes REGEX "^#include [\"<]")
  foreach(line ${includes})
    string(REGEX REPLACE "^#include [\"<]([^\">]+)[\">].*" "\\1" inc "${line}")
    if(inc MATCHES "^(volume|pacs|ui|app/pipeline|app/eval|app/cli/(commands|archive)|app/remote/remote(\\.h|_catalog))|^(vtk|itk|Q[A-Z]|curl/|libav|OpenImageIO)")
      message(FATAL_ERROR "${f} includes ${inc}: the decoder side must not reach it")
    endif()
    if(inc MATCHES "^(ibr|codec|app)/" AND EXISTS ${ROOT}/${inc})
      list(APPEND queue ${inc})
    endif()
  endforeach()
endwhile()
list(LENGTH seen n)
message(STATUS "the decoder side (${n} files, includes followed) reaches no scene, volume or heavy header")

# 3. The app folders depend one way: output <- remote client <- pipeline <- remote server, eval
# <- cli; the GUI (ui/) uses the pipeline and the remote client, never a command line.
set(rules
  "app/output:^(app/(pipeline|remote|eval|cli)|volume|pacs|codec|ui)/"
  "app/pipeline:^(app/(remote|eval|cli)|ui)/"
  "app/eval:^(app/(remote|cli)|ui)/"
  "app/remote:^(app/(eval|cli)|ui)/"
  "ui:^app/(eval|cli)/")
foreach(rule ${rules})
  string(REPLACE ":" ";" parts "${rule}")
  list(GET parts 0 dir)
  list(GET parts 1 forbidden)
  file(GLOB files ${ROOT}/${dir}/*.h ${ROOT}/${dir}/*.cc)
  foreach(f ${files})
    file(STRINGS ${f} includes REGEX "^#include \"")
    foreach(line ${includes})
      string(REGEX REPLACE "^#include \"([^\"]+)\".*" "\\1" inc "${line}")
      if(inc MATCHES "${forbidden}")
        message(FATAL_ERROR "${f} includes ${inc}: ${dir}/ must not depend on it")
      endif()
    endforeach()
  endforeach()
endforeach()
message(STATUS "app/ and ui/ depend one way")
