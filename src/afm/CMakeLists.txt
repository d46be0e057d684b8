find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
facedrive_module(afm DEPS head LIBS TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
