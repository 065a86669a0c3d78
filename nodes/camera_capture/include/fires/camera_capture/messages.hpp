// fires/camera_capture/messages.hpp — the camera capture stage's frames as messages: an 8-bit
// frame built straight into a FlatBuffer (no intermediate copy of the pixels), the ground truth
// of a simulated frame, and Wiimote blob reports as a BlobList.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fires/msgs/messages.hpp"
#include "fires/vision/rig.hpp"
#include "fires/vision/synthetic_camera.hpp"
#include "fires/vision/wiimote.hpp"
#include "fires/vision/wiimote_device.hpp"

namespace fires::camera_capture {

/// An 8-bit gray CameraFrame of `data` (width × height, rows `stride` apart), packed rows.
flatbuffers::Offset<msgs::CameraFrame> build_frame(flatbuffers::FlatBufferBuilder& b, const std::string& camera,
                                                   std::uint64_t index, const std::uint8_t* data, int width, int height,
                                                   int stride, std::int64_t exposure_start_ns, double exposure_s,
                                                   double gain, std::uint32_t dropped_before);

/// Ground truth of one simulated frame of camera `cam` (docs/architecture.md §2: for evaluation).
msgs::GroundTruthT ground_truth(const vision::SyntheticCamera::Frame& f, const vision::Rig& rig, std::size_t cam,
                                const std::string& camera_id);

/// One blob report (report-grid position, size), a BlobList entry with isotropic σ (px).
struct BlobReport {
  double x = 0, y = 0;
  double area = 0;
};

/// A BlobList of blob reports on a width × height grid; covariance σ² per axis.
msgs::BlobListT blob_list(const std::string& camera, std::uint64_t index, int width, int height,
                          const std::vector<BlobReport>& blobs, double sigma, std::int64_t exposure_start_ns);

/// The BlobList of an emulated Wiimote camera's reports of simulated frame f (width × height report
/// grid): blob_list() plus the exposure, the rig's background, read noise and detection threshold.
msgs::BlobListT wiimote_sim_blob_list(const vision::SyntheticCamera::Frame& f,
                                      const std::vector<vision::WiimoteReport>& reports, const vision::Rig& rig,
                                      const std::string& camera, int width, int height, double sigma);

/// The BlobList of one IR report of a real Wiimote (1024×768 grid; the driver reports no size).
msgs::BlobListT wiimote_blob_list(const vision::WiimoteIrFrame& f, const std::string& camera, std::uint64_t index,
                                  double sigma);

}  // namespace fires::camera_capture
