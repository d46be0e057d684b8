# Browser tests of the web player (web/): Debian's chromium driven by puppeteer-core (tools/node_modules),
# against `facedrive serve` and `facedrive play --dump-weights`. Skipped (exit 77) when node, chromium or
# the npm packages are missing.
add_executable(facedrive_write_synthetic_head write_synthetic_head.cpp)
target_link_libraries(facedrive_write_synthetic_head PRIVATE facedrive_afm)

set(web_work ${CMAKE_CURRENT_BINARY_DIR}/work)
add_test(NAME WebPlayerHeads
    COMMAND ${CMAKE_COMMAND} -DFACEDRIVE=$<TARGET_FILE:facedrive>
        -DWRITE_SYNTHETIC=$<TARGET_FILE:facedrive_write_synthetic_head>
        -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DWORK=${web_work}
        -P ${CMAKE_CURRENT_SOURCE_DIR}/make_test_heads.cmake)
set_tests_properties(WebPlayerHeads PROPERTIES FIXTURES_SETUP web_heads LABELS "web;integration")

add_test(NAME WebPlayerBrowserIntegration
    COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/web_player_test.mjs
        --facedrive $<TARGET_FILE:facedrive> --source ${CMAKE_SOURCE_DIR} --work ${web_work})
set_tests_properties(WebPlayerBrowserIntegration PROPERTIES FIXTURES_REQUIRED web_heads
    LABELS "web;integration" SKIP_RETURN_CODE 77 TIMEOUT 300)
