facedrive_module(head DEPS mpeg4)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# TinyGLTF is public: head/gltf_accessors.hpp reads tinygltf models.
target_link_libraries(facedrive_head PUBLIC TinyGLTF::TinyGLTF PRIVATE nlohmann_json::nlohmann_json)
