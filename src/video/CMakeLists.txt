#Video files written through FFmpeg's libraries: libavformat muxes, libavcodec encodes (libx264),
#libswscale converts BGR to YUV.
find_package(PkgConfig REQUIRED)
    pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavformat libavcodec libswscale libavutil)
        facedrive_module(video DEPS core LIBS ${OpenCV_LIBS})
            target_link_libraries(facedrive_video PRIVATE PkgConfig::FFMPEG)
