// fires/renderer/from_msgs.hpp — the messages the renderer draws, as the stage's plain structs
// (fires/renderer/live_view.hpp). Malformed parts (missing vectors, out-of-range indices) are left
// out, never trusted.
#pragma once

#include <map>
#include <string>

#include "fires/msgs/messages.hpp"
#include "fires/renderer/live_view.hpp"

namespace fires::renderer {

/// A grey image (Gray8, or the high byte of Gray16) with the blobs last seen for its camera.
CameraImage camera_image(const msgs::CameraFrame& frame, const msgs::BlobList* blobs);
std::vector<Eigen::Vector3d> led_points(const msgs::LedPoints3D& points);
std::vector<Eigen::Vector3d> stroke_points(const msgs::Stroke& stroke);
Curve curve(const msgs::SmoothedCurve& curve);
Network network(const msgs::PolylineMesh& mesh);
Surface surface(const msgs::SurfaceMesh& mesh);
/// "Draw", "Hole", ... (the Tool enum's names).
std::string tool_name(msgs::Tool tool);
/// "<severity> <code>: <text>".
std::string diagnostic_line(const msgs::Diagnostic& d);

}  // namespace fires::renderer
