#pragma once
// Tile reloads off the frame loop: a loader thread reads and merges the tiles around a new
// position estimate into the spare buffer (io::AutoStart::loadSpare) while the frame thread goes
// on tracking and locating with the loaded tiles; the frame thread swaps the new set in at a frame
// boundary (poll(): AutoStart::swapInSpare, the localizer's rebind). What mapfix-node does when
// the tracker is lost on a tile set (docs/HAL.md "Tile sets").
//
//   io::TileLoader loader;
//   loader.start(&auto_start);            // start-up: the thread (allocates once)
//   loader.startWithInit(&auto_start, source, intrinsics, options);  // or: the first load on it too
//   loader.request(north_m, east_m);      // frame thread: no allocation, never waits for a load
//   if (loader.poll() == io::TileLoader::Poll::kSwapped) ...   // each frame, before using the localizer
//
// Bounded: one load in flight; a request made meanwhile waits, and a newer one replaces it. No
// heap allocation on the frame thread (request, poll) after start(); the loader thread allocates
// only the text of an error. stop() (and the destructor) joins the thread, after the load in
// flight, if any, has finished (a load cannot be cut short: the spare buffer would be half written).
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "mapfix/io/auto_start.hpp"

namespace mapfix::io {

class TileLoader {
 public:
  enum class Poll { kNothing, kSwapped, kStarted, kFailed };

  TileLoader() = default;
  TileLoader(const TileLoader&) = delete;
  TileLoader& operator=(const TileLoader&) = delete;
  ~TileLoader() { stop(); }

  // Starts the loader thread for *auto_start (a tile set loaded around an estimate: its
  // tileReloader() is set), which must outlive stop(). The thread blocks every signal, so SIGINT
  // and SIGTERM reach the node's own threads.
  void start(AutoStart* auto_start);
  // The first load too on the loader thread (the first GPS fix: the frames must go on meanwhile):
  // starts the thread, which runs auto_start->init(source, intrinsics, options) (reading the set's
  // index or every tile, sizing the buffers, the localizer) before it serves request()s. The frame
  // thread must not touch *auto_start until poll() returns kStarted (then it is initialized and
  // the frame thread's) or kFailed (lastError(); init failed, the thread idles: stop() it).
  void startWithInit(AutoStart* auto_start, const LocateDbSource& source, const Intrinsics& intrinsics,
                     const AutoStartOptions& options);
  void stop();
  bool running() const { return thread_.joinable(); }

  // Frame thread: load the tiles around (north_m, east_m) unless they are the active ones. Returns
  // at once; replaces a request the loader has not started yet.
  void request(double north_m, double east_m);
  // Frame thread, between frames: a finished load is swapped in (kSwapped: the localizer now uses
  // the new tiles) or reported (kFailed: lastError(), the loaded tiles stay in use); a finished
  // first load (startWithInit) is kStarted (or kFailed); the loader is then free for the next
  // request. kNothing while a load runs or when none was asked for.
  Poll poll();
  // The last failure's text (a tile that fails its check, no tile there), valid until the next poll().
  const char* lastError() const { return error_text_; }
  // The position of the tiles the last kSwapped brought.
  double swappedNorthM() const { return swapped_north_m_; }
  double swappedEastM() const { return swapped_east_m_; }
  std::uint64_t loadsStarted() const;

  // For tests and benchmarks: waits (at most timeout_ms) until a load has finished and waits for
  // poll(); false on the timeout or when nothing is asked for.
  bool waitForLoad(double timeout_ms);
  // For tests: called on the loader thread before each load with its position (to hold a load
  // in flight, or slow it down). Set it before the request it should see.
  void setBeforeLoadHook(std::function<void(double north_m, double east_m)> hook);

 private:
  enum class State { kIdle, kLoading, kLoaded, kFailed };
  void run();
  void firstLoad(std::unique_lock<std::mutex>* lock);
  void launch();
  bool haveResult() const { return state_ == State::kLoaded || state_ == State::kFailed; }

  AutoStart* auto_start_ = nullptr;
  std::thread thread_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;  // a request, or stop (the loader waits on it)
  std::condition_variable done_;  // a load finished (waitForLoad waits on it)
  // Guarded by mutex_:
  State state_ = State::kIdle;
  bool pending_ = false, quit_ = false;
  double pending_north_m_ = 0, pending_east_m_ = 0;
  double loaded_north_m_ = 0, loaded_east_m_ = 0;  // the load of kLoaded / kFailed
  std::uint64_t loads_started_ = 0;
  std::function<void(double, double)> before_load_;
  std::function<bool(std::string*)> first_load_;  // startWithInit's init, until the loader ran it
  double first_north_m_ = 0, first_east_m_ = 0;
  bool result_is_first_ = false;                  // kLoaded / kFailed came from first_load_
  std::string error_;  // the loader thread's, read by poll() in kFailed
  // Frame thread only:
  char error_text_[256] = {};
  double swapped_north_m_ = 0, swapped_east_m_ = 0;
};

}  // namespace mapfix::io
