# Fuzz targets. In normal builds each links the plain corpus runner (fuzz_main.cc) and CI
# replays the corpus plus deterministic mutants; with clang, configure with
# -DIBRAC_LIBFUZZER=ON for coverage-guided fuzzing (docs/testing.md).
# The libFuzzer build also lets mutated chunks and messages past their CRCs (codec/archive.cc),
# so coverage grows behind them; the plain build below keeps every check.
if(IBRAC_LIBFUZZER)
  target_compile_definitions(codec PRIVATE IBRAC_FUZZ_NO_CRC)
endif()
function(ibrac_fuzz name source corpus mutants)
  if(IBRAC_LIBFUZZER)
    add_executable(${name} ${source})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)  # compiled as every library is
  else()
    add_executable(${name} ${source} fuzz_main.cc)
  endif()
  target_link_libraries(${name} PRIVATE ${ARGN})
  if(IBRAC_SANITIZE OR IBRAC_LIBFUZZER)
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/lsan_suppressions.cc)
  endif()
  add_test(NAME ${name} COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus}
    --mutate ${mutants})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV}")
endfunction()
ibrac_fuzz(path_fuzz path_fuzz.cc path 400 ibr)
ibrac_fuzz(tf_fuzz tf_fuzz.cc tf 400 volume)
ibrac_fuzz(volume_fuzz volume_fuzz.cc volume 200 volume)
# Each input costs a child process (ibrac-reader starts in about 0.08 s): 10 seeds x 30
# mutants here; longer runs by hand (docs/testing.md).
ibrac_fuzz(mesh_fuzz mesh_fuzz.cc mesh 30 volume)
target_compile_definitions(mesh_fuzz PRIVATE IBRAC_READER="$<TARGET_FILE:ibrac-reader>")
add_dependencies(mesh_fuzz ibrac-reader)
ibrac_fuzz(archive_fuzz archive_fuzz.cc archive 300 codec)
ibrac_fuzz(net_fuzz net_fuzz.cc net 2000 codec)
ibrac_fuzz(payload_fuzz payload_fuzz.cc payload 200 codec)
# What coverage-guided runs found (the minimized corpora of docs/testing.md's table, libFuzzer's
# -merge=1), replayed once each: every input that reached new code stays a regression input.
foreach(target payload net archive path)
  if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/found/${target})
    add_test(NAME ${target}_fuzz_found
      COMMAND ${target}_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/found/${target})
    set_tests_properties(${target}_fuzz_found PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV}")
  endif()
endforeach()
