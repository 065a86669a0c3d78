#include "jobs.hpp"

#include <exception>

namespace fires::meshviz {

void JobProgress::update(double fraction, const std::string& stage) {
  fraction_ = fraction < 0 ? 0 : fraction > 1 ? 1 : fraction;
  if (!stage.empty()) {
    std::lock_guard lock(mutex_);
    stage_ = stage;
  }
  check();
}

void JobProgress::check() const {
  if (cancel_.load()) throw JobCancelled{};
}

std::string JobProgress::stage() const {
  std::lock_guard lock(mutex_);
  return stage_;
}

JobRunner::~JobRunner() {
  if (worker_.joinable()) {
    cancel();
    worker_.join();
  }
}

bool JobRunner::start(std::string name, Work work, std::function<void()> on_done) {
  if (active_) return false;
  if (worker_.joinable()) worker_.join();
  name_ = std::move(name);
  progress_ = std::make_unique<JobProgress>();
  install_ = nullptr;
  result_ = Finished{};
  result_.name = name_;
  active_ = true;
  running_ = true;
  started_ = std::chrono::steady_clock::now();
  worker_ = std::thread([this, work = std::move(work), on_done = std::move(on_done)] {
    try {
      install_ = work(*progress_);
      result_.ok = true;
    } catch (const JobCancelled&) {
      result_.cancelled = true;
    } catch (const std::exception& e) {
      result_.error = e.what();
    } catch (...) {
      result_.error = "unknown error";
    }
    result_.seconds = elapsed();
    running_ = false;
    if (on_done) on_done();
  });
  return true;
}

double JobRunner::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
}

void JobRunner::cancel() {
  if (progress_) progress_->cancel_ = true;
}

std::optional<JobRunner::Finished> JobRunner::poll() {
  if (!active_ || running_.load()) return std::nullopt;
  if (worker_.joinable()) worker_.join();
  active_ = false;
  Finished f = result_;
  if (f.ok && install_) {
    try {
      install_();
    } catch (const std::exception& e) {
      f.ok = false;
      f.error = e.what();
    }
  }
  install_ = nullptr;
  return f;
}

std::optional<JobRunner::Finished> JobRunner::wait() {
  if (!active_) return std::nullopt;
  if (worker_.joinable()) worker_.join();
  return poll();
}

}  // namespace fires::meshviz
