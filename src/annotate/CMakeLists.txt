find_package(nlohmann_json 3 REQUIRED)
facedrive_module(annotate DEPS render detect LIBS ${OpenCV_LIBS})
target_link_libraries(facedrive_annotate PRIVATE nlohmann_json::nlohmann_json)
