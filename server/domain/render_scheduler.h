// One scheduler shares the cores among all render work: interactive session frames, REST
// renders, session refinement (accumulation while the camera is still) and batch-job frames, in
// that order of priority. Within a class, owners (sessions, jobs, REST clients) take turns, so
// one owner with many queued tasks cannot starve the others; and a REST render or batch frame
// that has waited past its class's bound goes before interactive frames, so that a steady
// stream of them (16 orbiting sessions) cannot starve scripts. Tasks run one at a time on the
// render thread, each using all cores through TBB (the renderer's tiles), so a frame finishes as
// soon as it can and the next choice is made with the newest queue.
#pragma once

#include <tbb/task_arena.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <list>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "server/domain/clock.h"

namespace de {

enum class Priority { interactive = 0, request = 1, refine = 2, batch = 3 };
inline constexpr int kPriorityCount = 4;
// How long a task of each class may wait before it goes first (zero: no bound; refinement
// waits while its own sessions move).
inline constexpr std::array<std::chrono::milliseconds, kPriorityCount> kMaxWait{
    std::chrono::milliseconds(0), std::chrono::milliseconds(250), std::chrono::milliseconds(0), std::chrono::milliseconds(2000)};

class RenderScheduler {
 public:
  // threads: cores for the renderer (0: all); clock: what tasks' waiting times are read from.
  explicit RenderScheduler(int threads, const Clock& clock = steady_clock());
  ~RenderScheduler();  // stop()s
  RenderScheduler(const RenderScheduler&) = delete;
  RenderScheduler& operator=(const RenderScheduler&) = delete;

  // Queues a task; returns false (and drops it) once stopped.
  bool post(Priority p, std::uint64_t owner, std::function<void()> task);

  // Queues `f` and waits for its result (rethrowing what it throws). Throws std::runtime_error
  // if the scheduler stops before `f` ran (stopped already, or dropped from the queue by stop()).
  template <class F>
  auto run(Priority p, std::uint64_t owner, F f) -> decltype(f()) {
    auto task = std::make_shared<std::packaged_task<decltype(f())()>>(std::move(f));
    auto result = task->get_future();
    // Only the queue holds the task, so that dropping it breaks the promise.
    if (!post(p, owner, [task = std::move(task)] { (*task)(); })) throw std::runtime_error("the server is shutting down");
    try {
      return result.get();
    } catch (const std::future_error&) {
      throw std::runtime_error("the server is shutting down");
    }
  }

  // Runs, on the calling thread, as many tasks as are queued now in classes more urgent than
  // `p`, most urgent first (not those posted meanwhile), then one task of a less urgent class
  // that has waited past its bound (a still frame of minutes may not hold a batch job back): a
  // long task calls this between its parts to let them in, and then goes on. Does nothing on any
  // thread but the scheduler's own.
  void run_waiting_above(Priority p);

  // Drains nothing more: queued tasks are dropped (their futures see broken promises), and the
  // running one is told to stop (stopping()) and waited for.
  void stop();
  // Whether stop() was called: a long task polls this to end early.
  bool stopping() const { return stop_requested_.load(std::memory_order_relaxed); }
  std::size_t queued(Priority p) const;
  int threads() const { return threads_; }

 private:
  struct OwnerQueue {
    std::uint64_t owner;
    struct Task {
      std::function<void()> run;
      Clock::time_point queued;
    };
    std::deque<Task> tasks;
  };
  void loop();
  bool take(std::function<void()>& task, int classes = kPriorityCount);  // with lock_ held; from the first `classes`
  int overdue_class(int from, int to) const;  // with lock_ held: a class in [from, to) whose next task waited too long, or −1
  void take_from(int p, std::function<void()>& task);  // with lock_ held
  void run(const std::function<void()>& task);

  int threads_;
  const Clock& clock_;
  tbb::task_arena arena_;
  mutable std::mutex lock_;
  std::condition_variable wake_;
  // Per class: owners in turn order; the front owner runs its next task, then goes to the back.
  std::array<std::list<OwnerQueue>, kPriorityCount> queues_;
  std::array<std::size_t, kPriorityCount> counts_{};
  bool stopping_ = false;
  std::atomic<bool> stop_requested_{false};
  std::thread worker_;
};

}  // namespace de
