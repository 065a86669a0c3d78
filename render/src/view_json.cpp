#include "fires/render/view_json.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fires::render {

namespace {
nlohmann::json rows_json(const Eigen::Matrix4d& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

[[noreturn]] void bad(const std::string& field, const std::string& why) {
  throw std::invalid_argument("view JSON: field '" + field + "' " + why + ".");
}

double finite_number(const nlohmann::json& v, const std::string& field) {
  if (!v.is_number() || !std::isfinite(v.get<double>())) bad(field, "holds a value that is not a finite number");
  return v.get<double>();
}

const nlohmann::json& member(const nlohmann::json& j, const char* field) {
  if (!j.is_object() || !j.contains(field)) bad(field, "is missing");
  return j[field];
}

Eigen::Matrix4d rows_from_json(const nlohmann::json& j, const char* field) {
  const nlohmann::json& rows = member(j, field);
  if (!rows.is_array() || rows.size() != 4) bad(field, "is not a list of 4 rows");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (!rows[r].is_array() || rows[r].size() != 4) bad(field, "has a row that is not 4 numbers");
    for (int c = 0; c < 4; ++c) m(r, c) = finite_number(rows[r][c], field);
  }
  return m;
}

int pixels(const nlohmann::json& j, const char* field) {
  const nlohmann::json& v = member(j, field);
  if (!v.is_number_integer() || v.get<long long>() < 1 || v.get<long long>() > 1'000'000)
    bad(field, "is not a positive whole number of pixels");
  return v.get<int>();
}
}  // namespace

nlohmann::json view_params_json(const ViewParams& view) {
  return {{"width", view.width},
          {"height", view.height},
          {"view", rows_json(view.view)},
          {"projection", rows_json(view.projection)},
          {"eye", {view.eye.x(), view.eye.y(), view.eye.z()}}};
}

ViewParams view_params_from_json(const nlohmann::json& json) {
  ViewParams v;
  v.width = pixels(json, "width");
  v.height = pixels(json, "height");
  v.view = rows_from_json(json, "view");
  v.projection = rows_from_json(json, "projection");
  const nlohmann::json& eye = member(json, "eye");
  if (!eye.is_array() || eye.size() != 3) bad("eye", "is not 3 numbers");
  for (int i = 0; i < 3; ++i) v.eye[i] = finite_number(eye[i], "eye");
  return v;
}

}  // namespace fires::render
