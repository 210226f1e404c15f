// Base64 (RFC 4648, standard alphabet, padded): the replay page embeds the camera's pictures as
// data: URLs, so that the page stays one file that works offline.
#pragma once

#include <string>
#include <string_view>

namespace kdrrf::viz {

std::string base64Encode(std::string_view bytes);

}  // namespace kdrrf::viz
