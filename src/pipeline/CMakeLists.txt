find_package(nlohmann_json 3 REQUIRED)
facedrive_module(pipeline DEPS aam track detect render LIBS ${OpenCV_LIBS})
target_link_libraries(facedrive_pipeline PRIVATE nlohmann_json::nlohmann_json)
