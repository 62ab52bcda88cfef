# Tests. Every ctest runs under `xvfb-run -a` in scripts/test.sh (VTK needs an X server).
find_package(GTest REQUIRED)
# One variable only: gtest_discover_tests splits a list of them into separate properties.
# Sanitizer options are compiled into the binaries instead (lsan_suppressions.cc,
# gui_sanitizer_options.cc).
set(IBRAC_TEST_ENV "IBRAC_TEST_TMP=${CMAKE_BINARY_DIR}/test_tmp")
include(GoogleTest)

# One test binary per library under test. The method's tests (ibr_tests: R_I, the encoder and
# decoder) and the codec's render their scenes with the phantoms and R_M, so they link volume.
add_executable(ibr_tests camera_test.cc camera_path_test.cc checksum_test.cc prediction_test.cc)
target_link_libraries(ibr_tests PRIVATE ibr volume GTest::gtest_main TBB::tbb)
target_include_directories(ibr_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(ibr_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV}")
add_executable(codec_tests codec_test.cc archive_test.cc video_coding_test.cc net_message_test.cc)
target_link_libraries(codec_tests PRIVATE codec volume GTest::gtest_main TBB::tbb PkgConfig::HWY)
target_include_directories(codec_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(codec_tests PRIVATE IBRAC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
if(IBRAC_SANITIZE)
  target_sources(codec_tests PRIVATE lsan_suppressions.cc)
endif()
gtest_discover_tests(codec_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV}")
add_executable(pacs_tests dicomweb_test.cc)
target_link_libraries(pacs_tests PRIVATE pacs GTest::gtest_main)
target_include_directories(pacs_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(pacs_tests DISCOVERY_TIMEOUT 60)

add_executable(volume_tests transfer_function_test.cc volume_io_test.cc ray_caster_test.cc
  phantom_test.cc surface_test.cc)
target_link_libraries(volume_tests PRIVATE volume codec GTest::gtest_main TBB::tbb PkgConfig::HWY
  ${ITK_LIBRARIES})
target_include_directories(volume_tests PRIVATE ${ITK_INCLUDE_DIRS})
target_compile_definitions(volume_tests PRIVATE IBRAC_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  IBRAC_BIN="$<TARGET_FILE:ibrac>")
add_dependencies(volume_tests ibrac)  # the child-process reader's helper
if(IBRAC_SANITIZE)
  target_sources(volume_tests PRIVATE lsan_suppressions.cc)
endif()
gtest_discover_tests(volume_tests DISCOVERY_TIMEOUT 60
  PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV}")

add_test(NAME cli_errors COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:ibrac>
  ${CMAKE_BINARY_DIR}/test_tmp/cli)
add_test(NAME visible_human_scale COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scale_test.sh
  $<TARGET_FILE:ibrac> ${CMAKE_BINARY_DIR}/test_tmp/scale)
set_tests_properties(visible_human_scale PROPERTIES TIMEOUT 900 RUN_SERIAL ON)
add_subdirectory(fuzz)

if(IBRAC_BUILD_UI)
  add_executable(ui_tests frame_image_test.cc)
  target_link_libraries(ui_tests PRIVATE ui GTest::gtest_main)
  gtest_discover_tests(ui_tests DISCOVERY_TIMEOUT 60)
  # The GUI under Xvfb (scripts/test.sh runs ctest inside xvfb-run).
  add_executable(gui_tests gui_test.cc)
  target_link_libraries(gui_tests PRIVATE ui_gui ibrac_cli GTest::gtest)
  target_compile_definitions(gui_tests PRIVATE IBRAC_BIN="$<TARGET_FILE:ibrac>"
    IBRAC_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  if(IBRAC_SANITIZE)
    target_sources(gui_tests PRIVATE gui_sanitizer_options.cc)
    target_sources(ibrac-gui PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/gui_sanitizer_options.cc)
  endif()
  vtk_module_autoinit(TARGETS gui_tests MODULES VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::GUISupportQt)
  gtest_discover_tests(gui_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV}")
  # A HiDPI screen (2 device pixels per logical one): the frame still fills the view.
  add_test(NAME gui_hidpi COMMAND gui_tests --gtest_filter=GuiTest.EachPane*:GuiTest.MouseDrag*)
  set_tests_properties(gui_hidpi PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV};QT_SCALE_FACTOR=2")
  # The program itself on the bundled sample head: the README's screenshot (docs/gui.png).
  add_test(NAME gui_screenshot_sample_head COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gui_screenshot.sh
    $<TARGET_FILE:ibrac-gui> ${CMAKE_BINARY_DIR}/test_tmp/test_artifacts)
  set_tests_properties(gui_screenshot_sample_head PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV}")
endif()

# The decoder side links no VTK, ITK or Qt: checked on the libraries' link interfaces.
add_test(NAME decoder_side_has_no_heavy_deps
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_deps.cmake)

# The decoder side built twice more with other optimisation flags: each must reproduce the
# encoder's final images bit for bit from a raw dump (tests/decode_check.sh).
file(GLOB IBR_CC CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/ibr/*.cc)
file(GLOB CODEC_CC CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/codec/*.cc)
add_executable(decode_check decode_check.cc)
target_link_libraries(decode_check PRIVATE codec ibr)
foreach(variant O0 native)
  add_executable(decode_check_${variant} decode_check.cc ${IBR_CC} ${CODEC_CC})
  target_include_directories(decode_check_${variant} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(decode_check_${variant} PRIVATE TBB::tbb nlohmann_json::nlohmann_json
    zstd::libzstd_shared PkgConfig::AOM PkgConfig::DAV1D PkgConfig::JXL PkgConfig::HWY
    ZLIB::ZLIB)
endforeach()
target_compile_options(decode_check_O0 PRIVATE -O0)
target_compile_options(decode_check_native PRIVATE -O3 -march=native)
# Highway 1.0.3 cannot dispatch from a -march=native baseline newer than its targets: the
# native build runs its static (native) target alone.
target_compile_definitions(decode_check_native PRIVATE HWY_COMPILE_ONLY_STATIC=1)
add_test(NAME decoder_bit_exact_across_builds
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/decode_check.sh $<TARGET_FILE:ibrac>
  ${CMAKE_BINARY_DIR}/test_tmp/decode_check $<TARGET_FILE:decode_check>
  $<TARGET_FILE:decode_check_O0> $<TARGET_FILE:decode_check_native>)

# video_mutations.py on a corpus archive: N mutants of its chunks of TYPES (default VFRM) behind
# mended CRCs, each an error line or a decode with every checksum matching.
function(archive_mutation_test name file n scratch)
  add_test(NAME ${name} COMMAND /usr/bin/python3
    ${CMAKE_CURRENT_SOURCE_DIR}/video_mutations.py $<TARGET_FILE:ibrac-decode>
    ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/archive/${file} ${n}
    ${CMAKE_BINARY_DIR}/test_tmp/${scratch} ${ARGN})
endfunction()

# Mutations behind the CRCs reach the AV1 and depth decoders: errors, never a crash.
archive_mutation_test(video_archive_mutations video_v2.ibrac 150 video_mutations)
# The same on a file with camera changes (warped frames, an anchor), one with pose changes and
# LEB128 lengths, a look-ahead one, and one with the warp's likely rules (VIDC's fifth byte).
foreach(kind camera_change pose_change lookahead likely)
  archive_mutation_test(video_archive_mutations_${kind} video_v2_${kind}.ibrac 100
    video_mutations_${kind})
endforeach()

# The lean layout (VIDC's sixth byte: implied frame indices and last lengths, binary32 poses)
# and the deflated META (ZMET): its frames, VIDC and ZMET.
archive_mutation_test(video_archive_mutations_lean video_v2_lean.ibrac 150 video_mutations_lean
  VFRM,VIDC,ZMET)

# The lean layout's key frame camera as a pose change from the origin camera: its frames.
archive_mutation_test(video_archive_mutations_key_pose video_v2_key_pose.ibrac 100
  video_mutations_key_pose VFRM)

# VIDC frame layout 2: short VFRM chunks (tag, LEB128 length, CRC), bare AV1 units, predicted
# poses, VIDC before ZMET and ZMET against the META dictionary.
archive_mutation_test(video_archive_mutations_short video_v2_short.ibrac 150 video_mutations_short
  VFRM,VIDC,ZMET)

# A version-1 archive with the prediction rules and the front plane: its HEAD, IFRM and PFRM.
archive_mutation_test(rules_archive_mutations v1_rules_front.ibrac 150 rules_mutations
  HEAD,IFRM,PFRM)
# I-frame planes in JPEG XL (coder 3): mutations reach libjxl's decoder behind the CRCs.
archive_mutation_test(jpeg_xl_archive_mutations v1_jpeg_xl.ibrac 150 jpeg_xl_mutations IFRM)
# Two references: predicted frames stored after the I-frame that follows them, naming both.
archive_mutation_test(two_reference_archive_mutations v1_two_references.ibrac 150
  two_reference_mutations PFRM,IFRM,INDX)
# The error-bounded layer: CORR chunks (mask and values, difference image) behind their CRCs.
archive_mutation_test(correction_archive_mutations v1_error_bound.ibrac 150 correction_mutations
  CORR)

# The error-bounded video coding: CORR chunks after short VFRM chunks, and those frames.
archive_mutation_test(video_correction_archive_mutations video_v2_error_bound.ibrac 150
  video_correction_mutations CORR,VFRM)
# The exact video coding (--max-error 0): CORR chunks holding intra images (JPEG XL).
archive_mutation_test(video_exact_archive_mutations video_v2_exact.ibrac 100
  video_exact_mutations CORR)

add_test(NAME decoder_links_no_heavy_libraries
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/decoder_deps.sh $<TARGET_FILE:ibrac-decode>)
add_test(NAME archive_commands COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/archive_cli_test.sh
  $<TARGET_FILE:ibrac> $<TARGET_FILE:ibrac-decode> ${CMAKE_BINARY_DIR}/test_tmp/archive_cli)
add_test(NAME prediction_rules_on_a_brain COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/prediction_rules_test.sh
  $<TARGET_FILE:ibrac> ${CMAKE_BINARY_DIR}/test_tmp/prediction_rules)
add_test(NAME compare_harness COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/compare_test.sh
  $<TARGET_FILE:ibrac> ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/test_tmp/compare)

add_executable(app_tests error_bound_test.cc live_session_test.cc)
target_link_libraries(app_tests PRIVATE app_pipeline GTest::gtest_main)
target_include_directories(app_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(app_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${IBRAC_TEST_ENV}")
add_test(NAME remote_loopback COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/remote_test.sh $<TARGET_FILE:ibrac>
  ${CMAKE_BINARY_DIR}/test_tmp/remote $<$<TARGET_EXISTS:remote_load>:$<TARGET_FILE:remote_load>>)
set_tests_properties(remote_loopback PROPERTIES TIMEOUT 120)
add_test(NAME pacs_dicomweb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pacs_test.sh $<TARGET_FILE:ibrac>
  ${CMAKE_BINARY_DIR}/test_tmp/pacs)
set_tests_properties(pacs_dicomweb PROPERTIES TIMEOUT 180)
