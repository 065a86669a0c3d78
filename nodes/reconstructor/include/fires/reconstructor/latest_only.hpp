// fires/reconstructor/latest_only.hpp — a worker thread that always works on the newest job.
//
// A rebuild takes longer than a person takes to edit, so networks can arrive faster than they are
// rebuilt. Queueing them would show every stale intermediate surface, later and later; dropping
// them all but the newest keeps the surface one rebuild behind the sketch at most. The worker
// runs one job at a time; a job submitted while one runs becomes the single pending job, and the
// pending job it replaces is dropped (counted). The caller's event loop watches notify_fd() and
// collects the results with take() on its own thread (the node publishes from there: its sockets
// belong to the loop thread).
//
//   LatestOnlyWorker<Job, Result> w([](Job& j) { return rebuild(j); });
//   w.submit(job);                       // from the loop thread, any time
//   loop.watch_fd(w.notify_fd(), POLLIN, [&](short) { for (auto& r : w.take()) publish(r); });
#pragma once

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <vector>

namespace fires::reconstructor {

template <class Job, class Result>
class LatestOnlyWorker {
 public:
  /// `work` runs on the worker thread, one job at a time; it must not throw (turn failures into
  /// results). Throws std::system_error when the eventfd cannot be created.
  explicit LatestOnlyWorker(std::function<Result(Job&)> work) : work_(std::move(work)) {
    fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "eventfd");
    thread_ = std::thread([this] { loop(); });
  }
  /// Discards the pending job, lets the running one finish, joins the thread.
  ~LatestOnlyWorker() {
    {
      std::lock_guard lock(mutex_);
      quit_ = true;
      pending_.reset();
    }
    wake_.notify_all();
    thread_.join();
    ::close(fd_);
  }
  LatestOnlyWorker(const LatestOnlyWorker&) = delete;
  LatestOnlyWorker& operator=(const LatestOnlyWorker&) = delete;

  /// Starts `job` when the worker is free, else makes it the pending job (dropping the older one).
  void submit(Job job) {
    {
      std::lock_guard lock(mutex_);
      ++submitted_;
      if (pending_) ++dropped_;
      pending_ = std::move(job);
    }
    wake_.notify_all();
  }
  /// The results finished since the last call, oldest first (and drains notify_fd()).
  std::vector<Result> take() {
    std::uint64_t n = 0;
    [[maybe_unused]] const auto r = ::read(fd_, &n, sizeof n);
    std::lock_guard lock(mutex_);
    std::vector<Result> out;
    out.swap(results_);
    return out;
  }
  /// Readable while results wait for take().
  int notify_fd() const { return fd_; }
  /// Nothing running, nothing pending, no result waiting for take().
  bool idle() const {
    std::lock_guard lock(mutex_);
    return !running_ && !pending_ && results_.empty();
  }
  /// Blocks until nothing runs and nothing is pending (results may wait for take()).
  void wait_done() {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return !running_ && !pending_; });
  }
  std::uint64_t submitted() const {
    std::lock_guard lock(mutex_);
    return submitted_;
  }
  /// Jobs replaced by a newer one before they started.
  std::uint64_t dropped() const {
    std::lock_guard lock(mutex_);
    return dropped_;
  }
  std::uint64_t completed() const {
    std::lock_guard lock(mutex_);
    return completed_;
  }

 private:
  void loop() {
    std::unique_lock lock(mutex_);
    for (;;) {
      wake_.wait(lock, [this] { return quit_ || pending_.has_value(); });
      if (quit_) return;
      Job job = std::move(*pending_);
      pending_.reset();
      running_ = true;
      lock.unlock();
      Result r = work_(job);
      lock.lock();
      running_ = false;
      ++completed_;
      results_.push_back(std::move(r));
      const std::uint64_t one = 1;
      [[maybe_unused]] const auto w = ::write(fd_, &one, sizeof one);
      done_.notify_all();
    }
  }

  std::function<Result(Job&)> work_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::optional<Job> pending_;
  std::vector<Result> results_;
  bool running_ = false, quit_ = false;
  std::uint64_t submitted_ = 0, dropped_ = 0, completed_ = 0;
  std::thread thread_;
};

}  // namespace fires::reconstructor
