facedrive_module(render DEPS afm detect LIBS ${OpenCV_LIBS})
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# Video encoding (video_sink.cpp): libavformat muxes, libavcodec encodes (libx264), libswscale converts.
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(facedrive_render PUBLIC PkgConfig::OSMESA PRIVATE PkgConfig::FFMPEG nlohmann_json::nlohmann_json)
