facedrive_module(core LIBS Eigen3::Eigen)
target_compile_definitions(facedrive_core PRIVATE FACEDRIVE_DEFAULT_ASSETS="${FACEDRIVE_DEFAULT_ASSETS}"
    FACEDRIVE_DATA_DIR="${CMAKE_SOURCE_DIR}/data")
