find_package(nlohmann_json 3 REQUIRED)
facedrive_module(track DEPS aam mpeg4 detect video LIBS ${OpenCV_LIBS} Threads::Threads)
target_link_libraries(facedrive_track PRIVATE nlohmann_json::nlohmann_json)
