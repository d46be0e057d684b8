# libFuzzer targets, one per reader, each calling facedrive's own parse function in-process (docs/fuzzing.md).
#
# With FACEDRIVE_BUILD_FUZZERS (clang; scripts/sanitize.sh and scripts/fuzz.sh configure that tree) each
# target is linked with -fsanitize=fuzzer against the ASan+UBSan, coverage-instrumented library. In every
# other build the same sources are linked with replay_main.cpp, so the reproducers of past findings
# (tests/data/fuzz/<target>/) replay as ordinary tests (ctest -L fuzz) with any compiler.
#
# To add a reader: write fuzz/<name>_fuzzer.cpp (LLVMFuzzerTestOneInput; a refusal is a facedrive::Error,
# anything else escaping is a finding), then add one facedrive_fuzzer() line to the list below:
#   NAME     target name (binary facedrive_fuzz_<name>)
#   MODULE   the facedrive module it links (its dependencies come along)
#   DICT     a libFuzzer dictionary in fuzz/dictionaries/ (text formats)
#   SEEDS    seed files, globs relative to the repository; "assets:" for the shared assets
#            ($FACEDRIVE_ASSETS), "generated:" for files facedrive_fuzz_seeds writes at run time.
# scripts/fuzz.sh reads the list this writes (targets.txt in this build folder) and fuzzes every entry.

set_property(GLOBAL PROPERTY FACEDRIVE_FUZZ_LINES "# name|binary|dictionary|seed globs (,-separated)\n")

# facedrive_fuzzers builds every target (and, in the fuzzing tree, the seed writer): scripts/fuzz.sh and
# scripts/sanitize.sh build it instead of the whole tree.
add_custom_target(facedrive_fuzzers)

function(facedrive_fuzzer name)
    cmake_parse_arguments(ARG "" "MODULE;DICT" "SEEDS" ${ARGN})
    set(target facedrive_fuzz_${name})
    add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzzer.cpp)
    add_dependencies(facedrive_fuzzers ${target})
    target_compile_options(${target} PRIVATE ${FACEDRIVE_WARNINGS})
    target_link_libraries(${target} PRIVATE facedrive_${ARG_MODULE})
    if(FACEDRIVE_BUILD_FUZZERS)
        target_link_options(${target} PRIVATE -fsanitize=fuzzer)
    else()
        target_sources(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    endif()
    set(dict "")
    if(ARG_DICT)
        set(dict ${CMAKE_CURRENT_SOURCE_DIR}/dictionaries/${ARG_DICT})
    endif()
    string(REPLACE ";" "," seeds "${ARG_SEEDS}")
    set_property(GLOBAL APPEND_STRING PROPERTY FACEDRIVE_FUZZ_LINES
                 "${name}|$<TARGET_FILE:${target}>|${dict}|${seeds}\n")
    # Replays every reproducer of a past finding (and must not crash, leak or hang).
    set(reproducers ${CMAKE_SOURCE_DIR}/tests/data/fuzz/${name})
    if(IS_DIRECTORY ${reproducers})
        # -runs=0: libFuzzer executes the folder's inputs once and stops (replay_main ignores it).
        add_test(NAME fuzz_regression_${name} COMMAND ${target} -runs=0 ${reproducers})
        set_tests_properties(fuzz_regression_${name} PROPERTIES LABELS fuzz TIMEOUT 120)
    endif()
endfunction()

# The list of targets (add new readers here).
facedrive_fuzzer(fap MODULE mpeg4 DICT fap.dict SEEDS tests/data/mpeg4/*.fap assets:fap/*.fap)
facedrive_fuzzer(pts MODULE core DICT pts.dict SEEDS assets:faces/*/*.pts)
facedrive_fuzzer(wfm MODULE candide DICT wfm.dict SEEDS assets:candide/candide3.wfm generated:wfm/*)
facedrive_fuzzer(aam MODULE aam SEEDS generated:aam/*)
facedrive_fuzzer(obj MODULE head DICT obj.dict SEEDS tests/data/head/*.obj generated:obj/*)
facedrive_fuzzer(gltf MODULE head DICT json.dict SEEDS tests/data/head/*.gltf generated:gltf/*)
facedrive_fuzzer(afm MODULE afm SEEDS generated:afm/*)
facedrive_fuzzer(head_description MODULE head DICT json.dict SEEDS data/heads/*.head.json)
facedrive_fuzzer(anatomy MODULE anatomy DICT json.dict SEEDS generated:anatomy/*)
facedrive_fuzzer(json MODULE core DICT json.dict SEEDS data/*/*.json)
facedrive_fuzzer(live_link_csv MODULE interop DICT live_link_csv.dict SEEDS generated:live_link_csv/*)
facedrive_fuzzer(fap_message MODULE serve DICT fap_message.dict SEEDS generated:fap_message/*)

get_property(lines GLOBAL PROPERTY FACEDRIVE_FUZZ_LINES)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/targets.txt CONTENT "${lines}")

if(NOT FACEDRIVE_BUILD_FUZZERS)
    return()
endif()
# Seeds for the binary formats, written at run time (never stored in the repository).
add_executable(facedrive_fuzz_seeds ${CMAKE_CURRENT_SOURCE_DIR}/seed_writer.cpp)
target_compile_options(facedrive_fuzz_seeds PRIVATE ${FACEDRIVE_WARNINGS})
target_include_directories(facedrive_fuzz_seeds PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(facedrive_fuzz_seeds PRIVATE facedrive_aam facedrive_afm facedrive_serve)
add_dependencies(facedrive_fuzzers facedrive_fuzz_seeds)
