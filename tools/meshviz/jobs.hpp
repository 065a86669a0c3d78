// One background job at a time (App. A: smoothing, simplification, reconstruction run "in a
// worker thread with a progress bar and Cancel"): the work runs on a worker thread and returns
// the step that installs its result, which the UI thread runs when it polls.
//
// Cancel: the work reports progress through JobProgress::update(), which throws JobCancelled
// once cancel() was asked for; the geometry library's flows call their progress hooks between
// iterations and restore or discard their input on an exception, so a cancelled job leaves the
// document untouched. Work that calls no hook for a while is cancelled at its next call.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace fires::meshviz {

struct JobCancelled {};

class JobProgress {
 public:
  /// Sets the fraction done (0..1) and the stage text; throws JobCancelled when cancelled.
  void update(double fraction, const std::string& stage = {});
  /// Throws JobCancelled when cancelled.
  void check() const;
  double fraction() const { return fraction_.load(); }
  std::string stage() const;
  bool cancelled() const { return cancel_.load(); }

 private:
  friend class JobRunner;
  std::atomic<double> fraction_{0};
  std::atomic<bool> cancel_{false};
  mutable std::mutex mutex_;
  std::string stage_;
};

class JobRunner {
 public:
  /// The work: runs on the worker; returns what the UI thread runs to install the result.
  using Work = std::function<std::function<void()>(JobProgress&)>;

  struct Finished {
    std::string name;
    bool ok = false;
    bool cancelled = false;
    std::string error;  ///< what() of the exception, when !ok && !cancelled
    double seconds = 0;
  };

  ~JobRunner();
  /// Starts `work` unless a job is running (then returns false). `on_done` is called on the
  /// worker thread when it ends (e.g. to wake the window's event loop).
  bool start(std::string name, Work work, std::function<void()> on_done = {});
  bool busy() const { return running_.load(); }
  /// True from start() until poll() has reported the job.
  bool active() const { return active_; }
  const std::string& name() const { return name_; }
  double fraction() const { return progress_ ? progress_->fraction() : 0; }
  std::string stage() const { return progress_ ? progress_->stage() : std::string(); }
  double elapsed() const;
  void cancel();
  /// UI thread: when the job has ended, joins it, runs its install step (on success) and
  /// reports it. An exception from the install step is reported as the job's error.
  std::optional<Finished> poll();
  /// Blocks until the job ends and polls it (headless runs, tests).
  std::optional<Finished> wait();

 private:
  std::thread worker_;
  std::atomic<bool> running_{false};
  bool active_ = false;
  std::string name_;
  std::unique_ptr<JobProgress> progress_;
  std::function<void()> install_;
  Finished result_;
  std::chrono::steady_clock::time_point started_;
};

}  // namespace fires::meshviz
