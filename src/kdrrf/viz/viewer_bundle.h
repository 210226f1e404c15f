// The replay page's JavaScript: viewer/src bundled by esbuild (three.js included) into one script,
// compiled into the library by cmake/embed_viewer_bundle.cmake so that `kdrrf view` needs no files
// at run time and its pages work offline.
#pragma once

#include <string_view>

namespace kdrrf::viz {

std::string_view viewerBundle();

}  // namespace kdrrf::viz
