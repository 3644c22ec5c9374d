// The loader thread of io::TileLoader. The hand-over is a small state machine under one mutex:
// idle -> loading (the loader took the request) -> loaded / failed (the result waits for the frame
// thread's poll()) -> idle. The loader writes only the spare buffer, and only while loading; the
// frame thread swaps only in loaded: so the two never touch the same tiles at once.
#include "mapfix/io/tile_loader.hpp"

#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <cstdio>

namespace mapfix::io {

void TileLoader::start(AutoStart* auto_start) {
  stop();
  auto_start_ = auto_start;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = State::kIdle;
    pending_ = quit_ = result_is_first_ = false;
    first_load_ = nullptr;
  }
  launch();
}

void TileLoader::startWithInit(AutoStart* auto_start, const LocateDbSource& source,
                               const Intrinsics& intrinsics, const AutoStartOptions& options) {
  stop();
  auto_start_ = auto_start;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = State::kLoading;  // from now: poll() waits for the init's result
    pending_ = quit_ = result_is_first_ = false;
    first_north_m_ = source.north_m, first_east_m_ = source.east_m;
    first_load_ = [auto_start, source, intrinsics, options](std::string* error) {
      return auto_start->init(source, intrinsics, options, error);
    };
  }
  launch();
}

void TileLoader::launch() {
  // The new thread inherits the signal mask: block everything while creating it, so a signal is
  // never handled on the loader (whose reads would just restart), then restore ours.
  sigset_t all, previous;
  sigfillset(&all);
  pthread_sigmask(SIG_SETMASK, &all, &previous);
  thread_ = std::thread([this] { run(); });
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}

void TileLoader::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void TileLoader::request(double north_m, double east_m) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_ = true;
    pending_north_m_ = north_m, pending_east_m_ = east_m;
  }
  wake_.notify_one();
}

TileLoader::Poll TileLoader::poll() {
  // The loader holds the mutex only for its hand-overs, never during a load: this waits microseconds.
  std::unique_lock<std::mutex> lock(mutex_);
  if (!haveResult()) return Poll::kNothing;
  Poll result = Poll::kFailed;
  if (state_ == State::kLoaded && result_is_first_) {
    result = Poll::kStarted;
  } else if (state_ == State::kLoaded) {
    std::string* error = &error_;  // a rebind failure is not expected (the arena was sized at init)
    if (auto_start_->swapInSpare(loaded_north_m_, loaded_east_m_, error)) {
      result = Poll::kSwapped;
      swapped_north_m_ = loaded_north_m_, swapped_east_m_ = loaded_east_m_;
    }
  }
  if (result == Poll::kFailed) std::snprintf(error_text_, sizeof error_text_, "%s", error_.c_str());
  state_ = State::kIdle;
  result_is_first_ = false;
  lock.unlock();
  wake_.notify_one();  // a request made during the load can start now
  return result;
}

std::uint64_t TileLoader::loadsStarted() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return loads_started_;
}

bool TileLoader::waitForLoad(double timeout_ms) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(timeout_ms);
  return done_.wait_until(lock, until, [this] { return haveResult(); });
}

void TileLoader::setBeforeLoadHook(std::function<void(double, double)> hook) {
  std::lock_guard<std::mutex> lock(mutex_);
  before_load_ = std::move(hook);
}

// The first load (startWithInit): as a reload, but the whole init, and nothing to swap.
void TileLoader::firstLoad(std::unique_lock<std::mutex>* lock) {
  ++loads_started_;
  const std::function<void(double, double)> hook = before_load_;
  const std::function<bool(std::string*)> init = std::move(first_load_);
  first_load_ = nullptr;
  const double north_m = first_north_m_, east_m = first_east_m_;
  lock->unlock();
  if (hook) hook(north_m, east_m);
  const bool loaded = init(&error_);
  lock->lock();
  state_ = loaded ? State::kLoaded : State::kFailed;
  result_is_first_ = true;
  loaded_north_m_ = north_m, loaded_east_m_ = east_m;
  done_.notify_all();
}

void TileLoader::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (first_load_) firstLoad(&lock);
  for (;;) {
    wake_.wait(lock, [this] { return quit_ || (pending_ && state_ == State::kIdle); });
    if (quit_) return;
    const double north_m = pending_north_m_, east_m = pending_east_m_;
    pending_ = false;
    // Checked here, not by request(): the active tiles are only swapped while no load runs.
    if (!auto_start_->wantsMove(north_m, east_m)) continue;
    state_ = State::kLoading;
    ++loads_started_;
    const std::function<void(double, double)> hook = before_load_;
    lock.unlock();
    if (hook) hook(north_m, east_m);
    const bool loaded = auto_start_->loadSpare(north_m, east_m, &error_);
    lock.lock();
    state_ = loaded ? State::kLoaded : State::kFailed;
    loaded_north_m_ = north_m, loaded_east_m_ = east_m;
    done_.notify_all();
  }
}

}  // namespace mapfix::io
