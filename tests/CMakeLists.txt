find_package(GTest REQUIRED)
include(GoogleTest)

# One GoogleTest binary per module: tests/<module>/*_test.cpp -> facedrive_<module>_tests.
# Tests that read the real shared assets are named *Integration* (ctest -R Integration selects them,
# -E Integration leaves them out; the web tests carry the label integration).
get_property(all_modules GLOBAL PROPERTY FACEDRIVE_MODULES)

# Helpers shared by the test binaries (tests/support). A static library: a binary takes the allocation
# counter, and with it the replaced malloc, only when one of its tests uses it.
add_library(facedrive_test_support STATIC support/allocation_counter.cpp)
target_include_directories(facedrive_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(facedrive_test_support PRIVATE ${FACEDRIVE_WARNINGS})

foreach(module ${all_modules} app)
    file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
    if(NOT test_sources)
        continue()
    endif()
    set(target facedrive_${module}_tests)
    add_executable(${target} ${test_sources})
    target_compile_options(${target} PRIVATE ${FACEDRIVE_WARNINGS})
    target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    if(module STREQUAL "app")
        target_link_libraries(${target} PRIVATE libfacedrive GTest::gtest_main)
        target_compile_definitions(${target} PRIVATE FACEDRIVE_CLI="$<TARGET_FILE:facedrive>")
        add_dependencies(${target} facedrive)
    else()
        target_link_libraries(${target} PRIVATE facedrive_${module} GTest::gtest_main)
    endif()
    target_link_libraries(${target} PRIVATE facedrive_test_support)
    target_compile_definitions(${target} PRIVATE
        FACEDRIVE_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
        FACEDRIVE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${module})
endforeach()

# The web player in a real browser (tests/web).
add_subdirectory(web)
