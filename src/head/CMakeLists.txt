facedrive_module(head DEPS mpeg4)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(facedrive_head PRIVATE TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
