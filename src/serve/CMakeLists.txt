find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
facedrive_module(serve DEPS core mpeg4 LIBS Boost::headers nlohmann_json::nlohmann_json Threads::Threads)
# The web player's folder (web/), served at /web/ unless $FACEDRIVE_WEB says otherwise.
target_compile_definitions(facedrive_serve PRIVATE FACEDRIVE_WEB_DIR="${CMAKE_SOURCE_DIR}/web")
