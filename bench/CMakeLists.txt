find_package(benchmark REQUIRED)
# Every bench/<name>_bench.cpp becomes bin/bench_<name>.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${bench_sources})
    get_filename_component(name ${source} NAME_WE)
    string(REGEX REPLACE "_bench$" "" name ${name})
    add_executable(bench_${name} ${source})
    target_compile_options(bench_${name} PRIVATE ${FACEDRIVE_WARNINGS})
    target_link_libraries(bench_${name} PRIVATE libfacedrive benchmark::benchmark)
endforeach()
# The landmark accuracy comparison runs OpenCV's FacemarkAAM (contrib module face) as a peer; it needs only
# the tracking modules and the training pipeline, as does the franck.webm tracking comparison.
find_package(OpenCV 4 REQUIRED COMPONENTS face)
foreach(name landmark_accuracy franck_tracking)
    set_target_properties(bench_${name} PROPERTIES LINK_LIBRARIES "")
    target_link_libraries(bench_${name} PRIVATE facedrive_pipeline)
endforeach()
target_link_libraries(bench_landmark_accuracy PRIVATE opencv_face)
