# Tests are organised by what they prove and labelled in CTest: unit (equations and parsers
# against closed forms), image (renders against closed forms and invariants), cli (the
# command line's messages and exit codes), sanitize (loaders under ASan+UBSan), slow.
find_package(GTest REQUIRED)
include(GoogleTest)

set(SHADE_ASSETS_DIR "${PROJECT_SOURCE_DIR}/../shared/assets" CACHE PATH "Optional real-model assets (tests skip without them)")

function(shade_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE shade::shade GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src ${SHADE_STB_INCLUDE_DIR})
  target_compile_definitions(${name} PRIVATE SHADE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                             SHADE_ASSETS="${SHADE_ASSETS_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

shade_test(test_unit unit
  test_math.cpp test_shading.cpp test_optics.cpp test_sensor.cpp test_geometry.cpp)
shade_test(test_loaders unit
  test_json.cpp test_scene.cpp test_obj.cpp test_models.cpp test_draco.cpp test_fuzz.cpp)
target_link_libraries(test_loaders PRIVATE draco::draco)
shade_test(test_image image
  test_raster.cpp test_trace.cpp test_image_io.cpp test_compare.cpp test_texture.cpp test_environment.cpp)
target_link_libraries(test_image PRIVATE ${SHADE_STB_LIBRARY})
# The path tracer: samplers against their pdfs (chi-square) and renders against closed forms.
shade_test(test_sampling stat test_sampling.cpp)
shade_test(test_path stat test_path.cpp)

# The loaders again, under AddressSanitizer and UndefinedBehaviorSanitizer.
if(SHADE_SANITIZED_LOADER_TESTS)
  set(SHADE_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  shade_add_library(shade_sanitized)
  target_compile_options(shade_sanitized PRIVATE ${SHADE_SANITIZE} -O1)
  target_link_options(shade_sanitized PUBLIC ${SHADE_SANITIZE})
  add_executable(test_loaders_sanitized test_json.cpp test_scene.cpp test_obj.cpp test_models.cpp test_draco.cpp test_fuzz.cpp)
  target_compile_options(test_loaders_sanitized PRIVATE ${SHADE_SANITIZE} -O1)
  target_link_libraries(test_loaders_sanitized PRIVATE shade_sanitized GTest::gtest_main draco::draco)
  target_include_directories(test_loaders_sanitized PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(test_loaders_sanitized PRIVATE SHADE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                                             SHADE_ASSETS="${SHADE_ASSETS_DIR}")
  gtest_discover_tests(test_loaders_sanitized TEST_PREFIX "sanitized." PROPERTIES LABELS sanitize DISCOVERY_TIMEOUT 60
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0;UBSAN_OPTIONS=print_stacktrace=1")
endif()

# The command line: messages and exit codes (cmake -P driver, tests/cli/run_cli.cmake).
include(cli/cli_tests.cmake)

# A downstream project finds the installed package and links shade::shade.
add_test(NAME downstream.find_package
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/downstream-work -DGENERATOR=${CMAKE_GENERATOR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/downstream/run_downstream.cmake)
set_tests_properties(downstream.find_package PROPERTIES LABELS slow TIMEOUT 600)

# The measured-metal table is what tools/derive_metals.py derives from the spectral data.
add_test(NAME metals.table_matches_spectral_data
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_metals_table.sh ${PROJECT_SOURCE_DIR} ${SHADE_ASSETS_DIR})
set_tests_properties(metals.table_matches_spectral_data PROPERTIES LABELS unit SKIP_RETURN_CODE 77)

# Every relative link of README.md and docs/ points at an existing file and heading.
add_test(NAME docs.links COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_links.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs.links PROPERTIES LABELS unit)

# Fuzzing (tests/fuzz): the committed corpus of every loader is replayed under ASan+UBSan on each
# run; with -DSHADE_FUZZ=ON and clang (preset "fuzz") the libFuzzer binaries are built too.
set(SHADE_FUZZ_TARGETS scene obj gltf ply stl dae)
foreach(t ${SHADE_FUZZ_TARGETS})
  add_executable(fuzz_replay_${t} fuzz/fuzz_targets.cpp fuzz/replay_main.cpp)
  target_compile_definitions(fuzz_replay_${t} PRIVATE SHADE_FUZZ_TARGET="${t}" SHADE_FUZZ_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
  if(SHADE_SANITIZED_LOADER_TESTS)
    target_compile_options(fuzz_replay_${t} PRIVATE ${SHADE_SANITIZE} -O1)
    target_link_libraries(fuzz_replay_${t} PRIVATE shade_sanitized)
  else()
    target_link_libraries(fuzz_replay_${t} PRIVATE shade::shade)
  endif()
  add_test(NAME fuzz.replay.${t} COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${t})
  # Assimp 5.2 leaks on some malformed files (inside the library, bounded per file): leaks are
  # checked by the sanitized loader tests, not here.
  set_tests_properties(fuzz.replay.${t} PROPERTIES LABELS sanitize TIMEOUT 300 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endforeach()
option(SHADE_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(SHADE_FUZZ)
  set(SHADE_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  shade_add_library(shade_fuzzlib)
  target_compile_options(shade_fuzzlib PRIVATE ${SHADE_FUZZ_FLAGS} -O1)
  foreach(t ${SHADE_FUZZ_TARGETS})
    add_executable(fuzz_${t} fuzz/fuzz_targets.cpp)
    target_compile_definitions(fuzz_${t} PRIVATE SHADE_FUZZ_TARGET="${t}" SHADE_FUZZ_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
    target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined -O1)
    target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(fuzz_${t} PRIVATE shade_fuzzlib)
  endforeach()
endif()

# The viewer's core without a window (only where the viewer is built).
if(TARGET shade_view_core)
  shade_test(test_viewer viewer test_viewer.cpp)
  target_link_libraries(test_viewer PRIVATE shade_view_core)
endif()

# The viewer (tests/viewer/viewer.sh): under Xvfb with Mesa; skipped (77) where shade-view was not
# built or xvfb-run is missing.
foreach(case matches_render edits_match_set saved_scene probe reload no_display not_built)
  add_test(NAME viewer.${case}
           COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.sh ${case} $<TARGET_FILE:shade_cli>
                   ${CMAKE_CURRENT_BINARY_DIR}/viewer-work ${CMAKE_CURRENT_SOURCE_DIR}/viewer/scene.json
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/quad.obj)
  set_tests_properties(viewer.${case} PROPERTIES LABELS viewer SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
