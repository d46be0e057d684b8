cmake_minimum_required(VERSION 3.22)
project(facedrive VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2 -DNDEBUG")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(FACEDRIVE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(FACEDRIVE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(FACEDRIVE_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)

# Hardening builds (scripts/sanitize.sh configures a clang tree with both): ASan + UBSan on every target,
# any finding aborts; the libFuzzer targets in fuzz/ also instrument the library for coverage.
option(FACEDRIVE_SANITIZE "Build everything with -fsanitize=address,undefined -fno-sanitize-recover" OFF)
option(FACEDRIVE_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; implies FACEDRIVE_SANITIZE)" OFF)
if(FACEDRIVE_SANITIZE OR FACEDRIVE_BUILD_FUZZERS)
    add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined)
endif()
if(FACEDRIVE_BUILD_FUZZERS)
    add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Where the shared assets live unless FACEDRIVE_ASSETS says otherwise at run time.
set(FACEDRIVE_DEFAULT_ASSETS "${CMAKE_SOURCE_DIR}/../shared/assets")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio objdetect highgui)
find_package(Threads REQUIRED)

# Warnings for our own code only.
set(FACEDRIVE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wno-missing-field-initializers)

# facedrive_module(NAME [DEPS module...] [LIBS target...])
# Every module is a static library facedrive_<NAME> built from src/<NAME>/*.cpp (detail/ included).
# DEPS names lower facedrive modules only, so a dependency cycle cannot link.
function(facedrive_module name)
    cmake_parse_arguments(ARG "" "" "DEPS;LIBS" ${ARGN})
    file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
    set(deps "")
    foreach(dep ${ARG_DEPS})
        list(APPEND deps facedrive_${dep})
    endforeach()
    if(NOT sources)
        # A module with headers only so far.
        add_library(facedrive_${name} INTERFACE)
        target_include_directories(facedrive_${name} INTERFACE ${CMAKE_SOURCE_DIR}/src)
        target_link_libraries(facedrive_${name} INTERFACE ${deps} ${ARG_LIBS})
    else()
        add_library(facedrive_${name} STATIC ${sources})
        target_include_directories(facedrive_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
        target_compile_options(facedrive_${name} PRIVATE ${FACEDRIVE_WARNINGS})
        if(FACEDRIVE_NATIVE)
            target_compile_options(facedrive_${name} PRIVATE -march=native)
        endif()
        target_link_libraries(facedrive_${name} PUBLIC ${deps} ${ARG_LIBS})
    endif()
    set_property(GLOBAL APPEND PROPERTY FACEDRIVE_MODULES ${name})
endfunction()

# Modules in dependency order (each only uses the ones above it).
add_subdirectory(src/core)
add_subdirectory(src/video)
add_subdirectory(src/mpeg4)
add_subdirectory(src/candide)
add_subdirectory(src/detect)
add_subdirectory(src/aam)
add_subdirectory(src/track)
add_subdirectory(src/head)
add_subdirectory(src/afm)
add_subdirectory(src/render)
add_subdirectory(src/annotate)
add_subdirectory(src/anatomy)
add_subdirectory(src/pipeline)
add_subdirectory(src/interop)
add_subdirectory(src/serve)

# libfacedrive: the whole library as one target.
get_property(all_modules GLOBAL PROPERTY FACEDRIVE_MODULES)
add_library(libfacedrive INTERFACE)
foreach(m ${all_modules})
    target_link_libraries(libfacedrive INTERFACE facedrive_${m})
endforeach()

add_subdirectory(src/app)

if(FACEDRIVE_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
endif()
if(FACEDRIVE_BUILD_FUZZERS OR FACEDRIVE_BUILD_TESTS)
    add_subdirectory(fuzz) # libFuzzer targets, or replays of their reproducers as tests
endif()
if(FACEDRIVE_BUILD_BENCHMARKS)
    add_subdirectory(bench)
endif()
