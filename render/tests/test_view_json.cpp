// The view JSON (view_json.hpp): what view_params_json writes, view_params_from_json reads back
// exactly (projection of points included), and a malformed view fails naming its field.
#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

#include "fires/render/view_json.hpp"

using namespace fires::render;
using Eigen::Vector3d;

namespace {
ViewParams sample_view() {
  Camera c;
  c.yaw = 0.7;
  c.pitch = -0.2;
  c.fit({{0.1, -0.2, 0.3}, 0.25}, 800.0 / 600.0);
  return c.view(800, 600);
}

std::string error_of(const nlohmann::json& j) {
  try {
    view_params_from_json(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("view JSON round trip: the same matrices, size and eye, through text too") {
  const ViewParams v = sample_view();
  const nlohmann::json j = view_params_json(v);
  CHECK(j["width"] == 800);
  CHECK(j["height"] == 600);
  CHECK(j["view"].size() == 4);
  CHECK(j["view"][0].size() == 4);
  CHECK(j["view"][1][2].get<double>() == v.view(1, 2));  // rows first
  // Through its text as a file holds it: doubles are printed round-trip exact.
  const ViewParams back = view_params_from_json(nlohmann::json::parse(j.dump()));
  CHECK(back.width == v.width);
  CHECK(back.height == v.height);
  CHECK(back.view == v.view);
  CHECK(back.projection == v.projection);
  CHECK(back.eye == v.eye);
  const Vector3d p(0.15, -0.1, 0.35);
  CHECK((back.project(p) - v.project(p)).norm() == 0);
}

TEST_CASE("view JSON: fields of the caller beside the view are ignored") {
  nlohmann::json j = view_params_json(sample_view());
  j["png"] = "final.png";
  j["curves"] = {1, 2};
  CHECK(view_params_from_json(j).width == 800);
}

TEST_CASE("view JSON: a malformed view fails naming the field") {
  const nlohmann::json good = view_params_json(sample_view());
  nlohmann::json j = good;
  j.erase("projection");
  CHECK(error_of(j) == "view JSON: field 'projection' is missing.");
  j = good;
  j["view"].erase(3);
  CHECK(error_of(j) == "view JSON: field 'view' is not a list of 4 rows.");
  j = good;
  j["view"][2] = {1, 2, 3};
  CHECK(error_of(j) == "view JSON: field 'view' has a row that is not 4 numbers.");
  j = good;
  j["projection"][0][0] = "x";
  CHECK(error_of(j) == "view JSON: field 'projection' holds a value that is not a finite number.");
  j = good;
  j["width"] = 0;
  CHECK(error_of(j) == "view JSON: field 'width' is not a positive whole number of pixels.");
  j = good;
  j["height"] = 2.5;
  CHECK(error_of(j) == "view JSON: field 'height' is not a positive whole number of pixels.");
  j = good;
  j["eye"] = {0, 1};
  CHECK(error_of(j) == "view JSON: field 'eye' is not 3 numbers.");
  CHECK(error_of(nlohmann::json::array()) == "view JSON: field 'width' is missing.");
}
