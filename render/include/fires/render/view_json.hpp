// The view a picture was drawn with, as JSON: one writer and one reader for every program that
// reports its camera beside a PNG (the renderer node's snapshot .json, `meshviz --json`'s "camera")
// and every test that projects points through it.
#pragma once

#include <nlohmann/json.hpp>

#include "fires/render/camera.hpp"

namespace fires::render {

/// {"width", "height" (pixels), "view" (world → eye), "projection" (eye → clip): 4×4 matrices as
/// lists of four rows, "eye": [x, y, z] (metres)}. A caller may add fields of its own beside them.
nlohmann::json view_params_json(const ViewParams& view);

/// The ViewParams of an object `view_params_json` wrote (extra fields are ignored).
/// Throws std::invalid_argument naming the field when one is missing or not of the written shape
/// (a positive width and height, 4×4 finite numbers, 3 finite numbers for the eye).
ViewParams view_params_from_json(const nlohmann::json& json);

}  // namespace fires::render
