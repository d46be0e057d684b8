find_package(nlohmann_json 3 REQUIRED)
facedrive_module(core LIBS Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_definitions(facedrive_core PRIVATE FACEDRIVE_DEFAULT_ASSETS="${FACEDRIVE_DEFAULT_ASSETS}"
    FACEDRIVE_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
