// Module serve: watching a head in a browser. An HTTP + WebSocket server (Boost.Beast) that serves the
// web player (web/), the head and FAP files, and pushes a live FAP stream to any number of browsers
// without ever slowing the sender; the stream's message format. It knows FAP frames (mpeg4) and files,
// not how frames are tracked or shown: app joins it to the live tracker (`facedrive live --serve`) and to
// FAP files (`facedrive serve`).
#pragma once

#include "serve/fap_message.hpp"
#include "serve/http_routes.hpp"
#include "serve/stream_server.hpp"
