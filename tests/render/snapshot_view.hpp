// The view a renderer snapshot was drawn with, read back from the .json the node writes beside
// each PNG (nodes/renderer: width, height, view and projection as 4×4 row lists).
#pragma once

#include <nlohmann/json.hpp>

#include "fires/render/camera.hpp"

namespace fires::test {

inline render::ViewParams snapshot_view(const nlohmann::json& j) {
  render::ViewParams v;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) {
      v.view(i, k) = j["view"][i][k].get<double>();
      v.projection(i, k) = j["projection"][i][k].get<double>();
    }
  v.width = j["width"];
  v.height = j["height"];
  return v;
}

}  // namespace fires::test
