#include "fires/camera_capture/capture.hpp"

#include <algorithm>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "fires/camera_capture/messages.hpp"
#include "fires/vision/v4l2_capture.hpp"
#include "fires/vision/wiimote_device.hpp"

namespace fires::camera_capture {

namespace {

/// Runs f; on an exception an error diagnostic `code` and exit 1. Whether f ran to the end.
template <class F>
bool guarded(Host& host, const char* code, const std::string& camera, F&& f) {
  try {
    f();
    return true;
  } catch (const std::exception& e) {
    host.diagnostic(true, code, e.what(), camera);
    host.stop(1);
    return false;
  }
}

/// The pieces, concatenated as a stream prints them (numbers in their shortest form: 30, 0.5).
template <class... A>
std::string text(const A&... a) {
  std::ostringstream s;
  (s << ... << a);
  return s.str();
}

double seconds_until(Host& host, std::int64_t t_ns) {
  return std::max(0.0, static_cast<double>(t_ns - host.now_ns()) * 1e-9);
}

/// A simulated camera on its frame schedule: emit(k, skipped) once frame k is complete, the
/// newest complete frame at each wake-up.
struct Pump {
  Host& host;
  std::optional<FrameSchedule> schedule;
  std::function<void(std::uint64_t, std::uint32_t)> emit;
  void arm() {
    host.after(seconds_until(host, schedule->next_due_ns()), [this] { tick(); });
  }
  void tick() {
    if (const auto due = schedule->due(host.now_ns())) {
      emit(due->first, due->second);
      if (schedule->done()) return host.stop(0);
    }
    arm();
  }
};

std::function<void()> simulated(const Params& p, Host& host, bool wiimote) {
  auto sim = std::make_shared<Simulation>(load_simulation(p, wiimote));
  const auto model = make_camera(*sim, p, 0).model();  // checks the camera's settings now
  auto wm = wiimote ? std::make_shared<vision::WiimoteCamera>(sim->rig, sim->camera, sim->rig.cameras[sim->camera].seed)
                    : nullptr;
  auto pump = std::make_shared<Pump>(Pump{host, {}, {}});
  return [&host, sim, p, pump, wm, model] {
    // The common epoch of every simulator in this launch (the firmware simulator uses it too).
    const std::int64_t epoch = host.epoch_ns();
    auto cam = std::make_shared<vision::SyntheticCamera>(make_camera(*sim, p, epoch));
    auto pixels = std::make_shared<std::vector<std::uint8_t>>(static_cast<std::size_t>(model.width) * model.height);
    pump->schedule.emplace(cam->clock(), p.frames);
    pump->emit = [&host, sim, p, cam, pixels, wm, w = model.width, h = model.height](std::uint64_t k,
                                                                                     std::uint32_t skipped) {
      const auto f = wm ? cam->frame(k) : cam->render(k, pixels->data(), w, p.noise);
      if (wm)
        host.blobs(wiimote_sim_blob_list(f, wm->observe(cam->spots(f), p.noise), sim->rig, p.camera, w, h,
                                         p.wiimote_sigma_px));
      else
        host.frame({p.camera, k, pixels->data(), w, h, w, f.exposure_start_ns, f.exposure_s, 1.0, skipped});
      host.truth(ground_truth(f, sim->rig, sim->camera, p.camera));
    };
    if (wm)
      host.info(text("wiimote camera '", p.camera, "' of rig '", sim->rig.name, "' at ", sim->rig.fps, " Hz"));
    else
      host.info(text("synthetic camera '", p.camera, "' of rig '", sim->rig.name, "' at ", sim->rig.fps,
                     " fps, motion epoch ", epoch, " ns, time scale ", p.time_scale));
    pump->arm();
  };
}

std::pair<std::function<void()>, std::function<void()>> v4l2(const Params& p, Host& host) {
  auto cam = std::make_shared<vision::V4l2Capture>(v4l2_options(p));  // V4l2Error: missing, busy, unsuitable
  host.info(cam->description());
  auto start = [&host, cam, id = p.camera, max = p.frames, count = std::int64_t{0}]() mutable {
    cam->start();
    host.watch(cam->fd(), [&host, cam, id, max, count]() mutable {
      guarded(host, "device_failed", id, [&] {
        while (auto f = cam->read()) {
          host.frame({id, f->sequence, f->data, f->width, f->height, f->stride, f->exposure_start_ns, f->exposure_s,
                      f->gain, f->dropped_before});
          if (f->dropped_before)
            host.diagnostic(false, "frames_dropped", std::to_string(f->dropped_before) + " frame(s) dropped", id);
          if (max > 0 && ++count >= max) return host.stop(0);
        }
      });
    });
  };
  return {start, [cam] { cam->stop(); }};
}

// A real Wiimote (libxwiimote): its on-board tracker's IR reports become BlobLists directly.
std::function<void()> wiimote_device(const Params& p, Host& host) {
  if (!vision::wiimote_device_supported())
    throw std::invalid_argument(
        "source 'wiimote' (a real Wiimote through libxwiimote) is not built in: "
        "libxwiimote-dev was not installed when this was configured");
#ifdef FIRES_HAVE_XWIIMOTE
  auto wm = std::make_shared<vision::WiimoteDevice>(p.wiimote_device);  // WiimoteError (std::invalid_argument)
  host.info("Wiimote '" + wm->syspath() + "': IR camera open");
  return [&host, wm, p, count = std::int64_t{0}]() mutable {
    host.watch(wm->fd(), [&host, wm, p, count]() mutable {
      guarded(host, "device_failed", p.camera, [&] {
        const bool alive = wm->dispatch([&](const vision::WiimoteIrFrame& f) {
          if (p.frames > 0 && count >= p.frames) return;
          host.blobs(wiimote_blob_list(f, p.camera, static_cast<std::uint64_t>(count++), p.wiimote_sigma_px));
        });
        if (!alive) {
          host.diagnostic(true, "device_gone", "Wiimote '" + wm->syspath() + "' disconnected", p.camera);
          host.stop(1);
        } else if (p.frames > 0 && count >= p.frames) {
          host.stop(0);
        }
      });
    });
  };
#else
  (void)host;
  return {};
#endif
}

std::function<void()> files(const Params& p, Host& host) {
  auto player = std::make_shared<FilePlayer>(p);  // std::invalid_argument
  host.info("files: " + player->description());
  // The step re-arms itself through a weak reference (a strong one would be a cycle); the start
  // function owns it.
  auto step = std::make_shared<std::function<void()>>();
  *step = [&host, player, id = p.camera, weak = std::weak_ptr(step)] {
    const auto& f = player->frame();
    host.frame({id, f.index, f.gray.ptr(), f.gray.cols, f.gray.rows, static_cast<int>(f.gray.step), player->frame_ns(),
                0.0, 0.0, 0});
    bool more = false;
    if (!guarded(host, "file_unreadable", id, [&] { more = player->advance(); })) return;
    if (!more) {
      host.info("files: end of the sequence");
      return host.stop(0);
    }
    if (auto self = weak.lock()) host.after(seconds_until(host, player->frame_ns()), [self] { (*self)(); });
  };
  return [&host, player, step, id = p.camera] {
    bool any = false;
    if (!guarded(host, "file_unreadable", id, [&] { any = player->start(host.epoch_ns()); })) return;
    any ? (*step)() : host.stop(0);
  };
}

}  // namespace

Capture::Capture(const Params& p, Host& host) {
  p.validate();
  if (p.source == "synthetic" || p.source == "wiimote-sim")
    start_ = simulated(p, host, p.source == "wiimote-sim");
  else if (p.source == "v4l2")
    std::tie(start_, stop_) = v4l2(p, host);
  else if (p.source == "files")
    start_ = files(p, host);
  else
    start_ = wiimote_device(p, host);
}

}  // namespace fires::camera_capture
